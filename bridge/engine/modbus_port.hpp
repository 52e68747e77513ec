#pragma once
// A Modbus TCP server the bridge republishes on (kind = "modbus-server"): each publish binding is a register
// map entry holding the corrected value, optionally with a health word beside it. The server runs its own
// thread over a shared register image (drivers/libmodbus/server.hpp); publish() only sets values.
#include <memory>
#include <optional>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/bus_port.hpp"
#include "bridge/engine/channel.hpp"
#include "drivers/libmodbus/server.hpp"
#include "drivers/units.hpp"
#include "bridge/validate/validator.hpp"

namespace hilgate::engine {

struct ModbusPortCounters {
    std::uint64_t values_set = 0;
    std::uint64_t set_errors = 0;  // values the register type cannot hold (counted, not sent)
};

class ModbusServerPort final : public BusPort {
public:
    ModbusServerPort(const config::BusConfig& bus, std::uint16_t index, bool open_devices);
    ~ModbusServerPort() override;

    // Binding keys: address, table (holding|input), type (f32, u16, i32, ...), order (ABCD, CDAB, BADC, DCBA),
    // scale, offset, unit (the register's unit; SI when absent), health_address (u16: 0 OK, 1 SUSPECT, 2 FAILED).
    void bind_output(std::size_t parameter, const config::ParameterConfig& p, const config::Binding& b) override;
    void start() override;  // after every binding: build the map, listen
    void attach(EventLoop&, PortHost&) override {}  // the server runs its own thread
    void publish(std::size_t parameter, const Decision& d, validate::Health health) override;
    std::string describe() const override;
    void counters(std::vector<NamedCounter>& out) const override;

    const ModbusPortCounters& counters() const { return counters_; }
    modbus::ServerCounters server_counters() const;

private:
    struct Out {
        std::size_t parameter;
        std::uint32_t value_entry;
        std::optional<std::uint32_t> health_entry;
        units::Conversion unit;
    };
    bool open_;
    std::vector<modbus::MapEntry> map_;
    std::vector<Out> outputs_;
    std::vector<std::vector<std::size_t>> by_parameter_;
    std::unique_ptr<modbus::ModbusServer> server_;
    std::string bind_ = "127.0.0.1";
    int port_ = 1502;
    ModbusPortCounters counters_;
};

}  // namespace hilgate::engine
