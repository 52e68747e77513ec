#pragma once
// The bridge latency harness's background load beside the measured ARINC-429 channels: CAN buses and Modbus
// devices in the `hilgate run` configuration, the external Modbus peers, and the counters hilgate reports for
// them (control socket `status` for the measured window, the final status table for the run's totals).
#include <sys/types.h>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hilgate::bench {

// Per bus name, its named counters (as hilgate's status lists them).
using BusCounters = std::map<std::string, std::map<std::string, std::uint64_t>>;

struct LoadPlan {
    int can_buses = 2;              // sensor buses, each with its own system-under-test bus
    double can_rate = 8000;         // frames/s the emulated sensors put on each sensor bus
    double model_rate_hz = 100;     // an emulated CAN parameter sends one frame per model tick at most
    int modbus_devices = 4;         // external peers (`hilgate emulate modbus`), one TCP server each
    double modbus_hz = 100;         // poll rate per device (3 f32 registers, one block read)
    std::vector<int> modbus_ports;  // the peers' ports, then the bridge's own Modbus server (republish)
    int stimulus_devices = 0;       // [[stimulus]] test sets (`hilgate emulate testset` peers), verified writes
    double stimulus_hz = 50;        // set-point cycles per second per device (altitude and CAS each)
    std::vector<int> stimulus_ports;

    int can_parameters_per_bus() const;
    double can_rate_planned() const { return can_parameters_per_bus() * model_rate_hz; }
};

// The [[bus]] and [[parameter]] tables of the CAN and Modbus load: each parameter is validated against some
// model output (the load's values are not what is measured) and republished.
std::string load_config(const LoadPlan& plan);

// Peers: one `hilgate emulate modbus` process per Modbus device and one `hilgate emulate testset` per stimulus
// device, started before hilgate and stopped after it.
struct Peers {
    std::vector<pid_t> pids;
    std::string dir;
};
Peers start_modbus_peers(const std::string& hilgate, LoadPlan& plan, const std::string& dir);
void stop_peers(Peers& peers);

std::optional<std::string> control_request(const std::string& socket_path, std::string_view request);
BusCounters parse_status_json(std::string_view json);   // the `status` reply's "buses" array
BusCounters parse_status_table(std::string_view text);  // the bus rows of the final status table

struct LoadResult {
    double window_s = 0;
    double can_in_per_s = 0, can_out_per_s = 0;  // per sensor bus into the bridge, per SUT bus out (means)
    double modbus_polls_per_s = 0;               // per device (mean)
    std::uint64_t can_emulated = 0, can_in = 0, can_out = 0, can_readback = 0;  // run totals, all buses
    std::uint64_t can_lost = 0;       // sequence gaps the bridge saw + loopback queue drops + send errors
    std::uint64_t can_in_flight = 0;  // sent and not yet read when hilgate stopped (not lost: it stopped)
    std::uint64_t modbus_polls = 0, modbus_values = 0, modbus_failed = 0;  // run totals, all devices
    std::uint64_t record_samples = 0, record_dropped = 0;
    std::uint64_t a429_write_drops =
        0;  // republished frames hilgate could not write (output pty full), run total
    std::uint64_t a429_input_errors = 0;  // framing errors and overruns on the ARINC-429 inputs, run total
    bool counters_seen = false;           // both control-socket samples were read: the rates mean something
};

LoadResult summarise_load(const LoadPlan& plan, const BusCounters& start, const BusCounters& end,
                          double window_s, const BusCounters& totals);
void parse_record_line(std::string_view hilgate_out, LoadResult& r);  // "Record: … (N samples, M dropped)"
std::uint64_t load_lost(const LoadResult& r);                         // what the load lost, record included

}  // namespace hilgate::bench
