#pragma once
// A Modbus device the bridge polls (kind = "modbus-client"): a sensor or a stimulus device (a pitot-static
// test set reporting its commanded altitude) over TCP or RTU. Each source binding is a register the poller
// reads on its period; publish bindings are registers the bridge writes (a stimulus's set-points). The poller
// runs one worker thread per link and wakes the event loop through an eventfd (drivers/libmodbus/poller.hpp).
// On an emulated bus hilgate also plays the device: a Modbus TCP server on the bus's address serves the
// models' realisations, and the bridge polls it like the real one.
#include <memory>
#include <optional>
#include <vector>

#include "bridge/engine/bus_port.hpp"
#include "drivers/libmodbus/link.hpp"
#include "drivers/libmodbus/poller.hpp"
#include "drivers/libmodbus/server.hpp"
#include "drivers/units.hpp"

namespace hilgate::engine {

struct ModbusClientCounters {
    std::uint64_t values_in = 0;
    std::uint64_t failed_polls = 0;
    std::uint64_t unread_at_stop = 0;  // results the poller completed after the loop's last read (run over)  // results with a timeout, exception, CRC or decode error (per register)
    std::uint64_t writes = 0, write_errors = 0;
    std::uint64_t emulated_out = 0;
};

class ModbusClientPort final : public BusPort {
  public:
    // Bus keys: host + port (TCP) or device + baud, parity, data_bits, stop_bits, rs485 (RTU); slave,
    // period_ms, response_timeout_ms, retries, stale_after.
    ModbusClientPort(const config::BusConfig& bus, std::uint16_t index, bool open_devices);
    ~ModbusClientPort() override;

    // Binding keys: address, table, type, order, scale, offset, unit, period_ms (sources).
    Intervals bind_input(std::size_t parameter, const config::ParameterConfig& p,
                         const config::Binding& b) override;
    void bind_output(std::size_t parameter, const config::ParameterConfig& p,
                     const config::Binding& b) override;
    void start() override;
    void stop() override;
    void attach(EventLoop& loop, PortHost& host) override;
    void publish(std::size_t parameter, const Decision& d, validate::Health health) override;
    void emulate(std::size_t parameter, double t_s, double value_si, const WordFault& fault) override;
    std::string describe() const override;
    void counters(std::vector<NamedCounter>& out) const override;

    const ModbusClientCounters& counters() const { return counters_; }
    // The resolution a bound source's values get: one count of an integer type in SI, 0 for floating-point
    // types (replay gives recorded samples the live one).
    double input_quantum_si(std::size_t parameter) const {
        return entries_[*input_entry_.at(parameter)].quantum_si;
    }
    // The wall-clock poll period of a bound source (the engine scales it by the speed, as its intervals).
    double input_poll_period_s(std::size_t parameter) const {
        const auto& e = device_.map[*input_entry_.at(parameter)];
        return (e.period_ms ? e.period_ms : device_.period_ms) * 1e-3;
    }
    modbus::DeviceCounters device_counters() const;

  private:
    struct Entry {
        std::size_t parameter;
        units::Conversion unit;
        bool output;
        double quantum_si = 0;  // Measurement::quantum of its values
    };
    void on_readable();

    bool open_;
    modbus::DeviceSettings device_;
    std::vector<Entry> entries_;                                            // parallel to device_.map
    std::vector<std::optional<std::uint32_t>> input_entry_, output_entry_;  // per parameter
    std::unique_ptr<modbus::ModbusPoller> poller_;
    std::unique_ptr<modbus::ModbusServer> device_server_;  // the emulated device
    std::uint32_t device_id_ = 0;
    // An emulated device is polled once the models have set every register it serves (not its zeros).
    std::vector<bool> emulated_set_;
    std::size_t emulated_missing_ = 0;
    ModbusClientCounters counters_;
    PortHost* host_ = nullptr;
};

}  // namespace hilgate::engine
