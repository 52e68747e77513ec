// `hilgate emulate modbus`: an emulated Modbus device (by default an air-data test set / pitot-static
// stimulus) serving a schedule of values through a register map, over TCP and/or as an RTU slave.
#include <fmt/format.h>
#include <time.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>
#include <thread>
#include <vector>

#include "bridge/cli/command.hpp"
#include "bridge/cli/modbus_support.hpp"
#include "drivers/libmodbus/server.hpp"
#include "drivers/modbus/map_toml.hpp"

namespace hilgate::cli {

std::string emulate_modbus_manual() {
    return R"(hilgate emulate modbus - an emulated Modbus device (TCP server and/or RTU slave)

SYNOPSIS
  hilgate emulate modbus [CONFIG] [--tcp HOST:PORT] [--rtu DEVICE [--baud N] [--parity N|E|O]
                         [--stop-bits 1|2] [--rs485]] [--slave N] [--rate HZ] [--duration S]
                         [--exception CODE] [--delay-ms MS] [--no-response] [--freeze] [--bad-crc]
                         [--fault-at S] [--fault-until S]

DESCRIPTION
  Serves the values of a schedule through a register map, as the device would: a system under test, the
  gateway's own client, mbpoll or any SCADA tool can read it over Modbus TCP or RTU. Without CONFIG it plays
  an air-data test set (pitot-static stimulus) reporting its commanded values in holding registers:
    HR 0-1  altitude_ft          f32 ABCD, sine 10000 +- 5000 ft over 120 s
    HR 2-3  airspeed_kt          f32 ABCD, ramp 100 -> 300 kt over 60 s
    HR 4-5  vertical_speed_fpm   f32 ABCD, sine 0 +- 1000 ft/min over 120 s (the altitude's derivative)
    HR 10   status               u16, 1 = controlling
    coil 0  control_on           1
  CONFIG (TOML) holds [[register]] tables (name, table, address, type, order, scale, offset, unit; see
  drivers/modbus/map_toml.hpp) each with an optional schedule: a number, or {kind = "constant", value},
  {kind = "ramp", from, to, period_s} (sawtooth) or {kind = "sine", offset, amplitude, period_s, phase_deg};
  and an optional [server] table with tcp = "HOST:PORT", rtu = DEVICE, baud, parity, stop_bits, slave, rate_hz.
  Command-line options override [server]. Values come from the schedule; to serve the sensor models'
  values instead, give `hilgate run` a modbus-client bus with emulate = true (as the demo's test set).
  Registers that clients write (FC 5/6/15/16) keep the written value until the schedule next updates them;
  registers without a schedule keep what clients write.
  Faults (--exception, --delay-ms, --no-response, --freeze, --bad-crc) apply from --fault-at (default 0) until
  --fault-until (default: forever); SIGUSR1 toggles them on and off at run time.
  The TCP server binds 127.0.0.1:1502 unless told otherwise; port 0 picks a free one. The address it listens
  on is printed to stderr. On exit the server's counters are printed to stderr.

OPTIONS
  --tcp HOST:PORT   serve Modbus TCP here (default 127.0.0.1:1502 when no --rtu is given)
  --rtu DEVICE      serve as an RTU slave on this serial port or pty (e.g. one end of a socat pty pair)
  --baud N          RTU baud rate (default 19200); --parity N|E|O (default E); --stop-bits 1|2 (default 1)
  --rs485           switch the port to RS-485 mode (TIOCSRS485; not needed on USB adapters)
  --slave N         RTU slave address (default 1)
  --rate HZ         schedule update rate (default 50)
  --duration S      stop after S seconds (default: until SIGINT/SIGTERM)
  --exception CODE  answer every request with this exception code (1..11)
  --delay-ms MS     delay every response
  --no-response     answer nothing (clients time out)
  --freeze          keep serving the values of the moment the fault starts
  --bad-crc         RTU: send responses with a corrupted CRC

EXAMPLES
  hilgate emulate modbus --tcp 127.0.0.1:1502
  mbpoll -m tcp -p 1502 -a 1 -r 1 -c 2 -t 4:float -B 127.0.0.1
  socat pty,raw,echo=0,link=/tmp/mb0 pty,raw,echo=0,link=/tmp/mb1 &
  hilgate emulate modbus adc.toml --rtu /tmp/mb0 --baud 19200 --parity N --slave 5
  hilgate emulate modbus --tcp 127.0.0.1:1502 --no-response --fault-at 10 --fault-until 20

EXIT CODES
  0 done, 2 bad options, configuration or port
)";
}

namespace {

using modbus_tool::Schedule;

struct Emulated {
    std::vector<modbus::MapEntry> map;
    std::vector<std::optional<Schedule>> schedules;  // per map entry
};

Emulated air_data_test_set() {
    Emulated e;
    auto add = [&](std::string name, modbus::Table table, std::uint16_t address, modbus::ValueType type,
                   std::string unit, Schedule s) {
        modbus::MapEntry m;
        m.name = std::move(name);
        m.table = table;
        m.address = address;
        m.type = type;
        m.unit = std::move(unit);
        e.map.push_back(std::move(m));
        e.schedules.push_back(s);
    };
    using K = Schedule::Kind;
    add("altitude_ft", modbus::Table::holding, 0, modbus::ValueType::f32, "ft",
        Schedule{.kind = K::sine, .offset = 10000, .amplitude = 5000, .period_s = 120});
    add("airspeed_kt", modbus::Table::holding, 2, modbus::ValueType::f32, "kt",
        Schedule{.kind = K::ramp, .from = 100, .to = 300, .period_s = 60});
    // d/dt of 5000 sin(2 pi t / 120) ft is 5000 * 2 pi / 120 cos(...) ft/s = 15708 cos(...) ft/min.
    add("vertical_speed_fpm", modbus::Table::holding, 4, modbus::ValueType::f32, "ft/min",
        Schedule{.kind = K::sine,
                 .offset = 0,
                 .amplitude = 5000 * 2 * 3.141592653589793 / 120 * 60,
                 .period_s = 120,
                 .phase_deg = 90});
    add("status", modbus::Table::holding, 10, modbus::ValueType::u16, "", Schedule{.value = 1});
    add("control_on", modbus::Table::coil, 0, modbus::ValueType::boolean, "", Schedule{.value = 1});
    return e;
}

Emulated from_config(const std::string& path, const toml::table& root) {
    Emulated e;
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    auto map = modbus::parse_register_map(text, path);
    if (!map) throw UsageError(map.error().what());
    if (map->empty()) throw UsageError(path + ":1: no [[register]] tables");
    e.map = std::move(*map);
    const toml::array* regs = root["register"].as_array();
    for (std::size_t i = 0; i < e.map.size(); ++i) {
        const toml::node* s = (*regs)[i].as_table()->get("schedule");
        if (s && e.map[i].type == modbus::ValueType::string)
            modbus_tool::fail_at(path, *s, "strings take no schedule");
        e.schedules.push_back(s ? std::optional(modbus_tool::schedule_from(*s, path)) : std::nullopt);
    }
    return e;
}

struct Options {
    std::string config, tcp, rtu, parity = "E";
    int baud = 19200, stop_bits = 1, slave = 1;
    bool rs485 = false;
    double rate_hz = 50, duration_s = 0, fault_at_s = 0, fault_until_s = 0;
    modbus::ServerFaults faults;
    int exception = 0;
};

void apply_server_table(const toml::table& root, const std::string& path, Options& o, CLI::App& app) {
    const toml::table* server = root["server"].as_table();
    if (!server) return;
    auto unset = [&](const char* option) { return app.count(option) == 0; };
    if (unset("--tcp")) o.tcp = (*server)["tcp"].value_or(o.tcp);
    if (unset("--rtu") && server->contains("rtu")) {
        const auto line = modbus_tool::serial_from(*server, path);
        o.rtu = line.device;
        if (unset("--baud")) o.baud = line.baud;
        if (unset("--parity")) o.parity = std::string(1, line.parity);
        if (unset("--stop-bits")) o.stop_bits = line.stop_bits;
        if (unset("--rs485")) o.rs485 = line.rs485;
    }
    if (unset("--slave")) o.slave = static_cast<int>((*server)["slave"].value_or(std::int64_t{o.slave}));
    if (unset("--rate")) o.rate_hz = (*server)["rate_hz"].value_or(o.rate_hz);
}

void start_transports(modbus::ModbusServer& server, const Options& o) {
    if (!o.tcp.empty()) {
        const auto ep = modbus_tool::parse_endpoint(o.tcp, 1502);
        auto started = server.start_tcp({.bind = ep.host, .port = ep.port});
        if (!started) throw UsageError(started.error());
        std::cerr << "hilgate: modbus tcp server on " << ep.host << ":" << server.tcp_port() << std::endl;
    }
    if (!o.rtu.empty()) {
        modbus::SerialLine line{o.rtu, o.baud, modbus_tool::parse_parity(o.parity), 8, o.stop_bits, o.rs485};
        auto started = server.start_rtu({line, o.slave});
        if (!started) throw UsageError(started.error());
        std::cerr << "hilgate: modbus rtu slave " << o.slave << " on " << modbus::describe(line) << std::endl;
    }
}

void run_schedule(modbus::ModbusServer& server, const Emulated& e, const Options& o) {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    const auto step =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate_hz));
    const auto& f = o.faults;
    const bool any_fault = f.exception_code || f.delay_ms || f.no_response || f.frozen || f.corrupt_crc;
    bool faults_on = false, toggled = false;
    std::uint64_t set_errors = 0;
    for (auto next = start;; next += step) {
        const double t = std::chrono::duration<double>(Clock::now() - start).count();
        if (modbus_tool::stop_requested() || (o.duration_s > 0 && t >= o.duration_s)) break;
        if (modbus_tool::take_toggle_request()) toggled = !toggled;
        const bool in_window =
            any_fault && t >= o.fault_at_s && (o.fault_until_s <= 0 || t < o.fault_until_s);
        if (any_fault && (in_window != toggled) != faults_on) {
            faults_on = !faults_on;
            server.set_faults(faults_on ? o.faults : modbus::ServerFaults{});
            std::cerr << "hilgate: faults " << (faults_on ? "on" : "off")
                      << " at t=" << fmt::format("{:.2f}", t) << " s" << std::endl;
        }
        for (std::uint32_t i = 0; i < e.map.size(); ++i)
            if (e.schedules[i] && !server.set(i, e.schedules[i]->at(t))) ++set_errors;
        std::this_thread::sleep_until(next + step);
    }
    const auto c = server.counters();
    std::cerr << fmt::format(
        "hilgate: emulate modbus: {} requests, {} responses, {} exceptions, {} swallowed, {} delayed, "
        "{} bad-crc sent, {} bad tcp frames, {} rtu receive errors, {} clients ({} rejected), "
        "{} values out of their register's range\n",
        c.requests, c.responses, c.exceptions, c.swallowed, c.delayed, c.corrupted, c.bad_frames,
        c.rtu_errors, c.clients_accepted, c.clients_rejected, set_errors);
}

}  // namespace

int run_emulate_modbus(int argc, char** argv) {
    CLI::App app{"emulated Modbus device", "hilgate emulate modbus"};
    Options o;
    app.add_option("config", o.config);
    app.add_option("--tcp", o.tcp);
    app.add_option("--rtu", o.rtu);
    app.add_option("--baud", o.baud)->check(CLI::PositiveNumber);
    app.add_option("--parity", o.parity);
    app.add_option("--stop-bits", o.stop_bits)->check(CLI::Range(1, 2));
    app.add_flag("--rs485", o.rs485);
    app.add_option("--slave", o.slave)->check(CLI::Range(1, 247));
    app.add_option("--rate", o.rate_hz)->check(CLI::Range(0.1, 10000.0));
    app.add_option("--duration", o.duration_s)->check(CLI::NonNegativeNumber);
    app.add_option("--exception", o.exception)->check(CLI::Range(1, 11));
    app.add_option("--delay-ms", o.faults.delay_ms);
    app.add_flag("--no-response", o.faults.no_response);
    app.add_flag("--freeze", o.faults.frozen);
    app.add_flag("--bad-crc", o.faults.corrupt_crc);
    app.add_option("--fault-at", o.fault_at_s)->check(CLI::NonNegativeNumber);
    app.add_option("--fault-until", o.fault_until_s)->check(CLI::NonNegativeNumber);
    if (!parse(app, argc, argv, emulate_modbus_manual())) return 0;
    o.faults.exception_code = static_cast<std::uint8_t>(o.exception);

    Emulated emulated = air_data_test_set();
    if (!o.config.empty()) {
        const toml::table root = modbus_tool::load_toml(o.config);
        emulated = from_config(o.config, root);
        apply_server_table(root, o.config, o, app);
    }
    if (o.tcp.empty() && o.rtu.empty()) o.tcp = "127.0.0.1:1502";
    modbus_tool::parse_parity(o.parity);

    modbus::ModbusServer server(emulated.map);
    for (std::uint32_t i = 0; i < emulated.map.size(); ++i)
        if (emulated.schedules[i]) server.set(i, emulated.schedules[i]->at(0));
    modbus_tool::install_stop_signals();
    start_transports(server, o);
    run_schedule(server, emulated, o);
    server.stop();
    return 0;
}

}  // namespace hilgate::cli
