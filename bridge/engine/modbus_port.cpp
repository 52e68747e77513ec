#include "bridge/engine/modbus_port.hpp"

#include "bridge/config/toml_reader.hpp"

namespace hilgate::engine {

using config::ConfigError;

ModbusServerPort::ModbusServerPort(const config::BusConfig& bus, bool open_devices) : bus_(&bus), open_(open_devices) {
    config::check_keys(bus.extra, {"bind", "port"}, "a modbus-server bus");
    bind_ = config::get<std::string>(bus.extra, "bind").value_or(bind_);
    port_ = static_cast<int>(config::get<std::int64_t>(bus.extra, "port").value_or(port_));
    if (port_ < 0 || port_ > 65535) throw ConfigError(bus.file, bus.line, "port must be 0..65535");
}

ModbusServerPort::~ModbusServerPort() {
    if (server_) server_->stop();
}

void ModbusServerPort::bind_output(std::size_t parameter, const std::string& name, const config::Binding& b) {
    config::check_keys(b.spec, {"address", "table", "type", "order", "scale", "offset", "unit", "health_address"},
                       "a publish binding on a modbus-server bus");
    const auto fail = [&](const std::string& m) -> void { throw ConfigError(b.file, b.line, m); };
    modbus::MapEntry e;
    e.name = name;
    const auto address = config::get<std::int64_t>(b.spec, "address");
    if (!address || *address < 0 || *address > 65535) fail("a modbus publish binding needs address = 0..65535");
    e.address = static_cast<std::uint16_t>(*address);
    const auto table = modbus::parse_table(config::get<std::string>(b.spec, "table").value_or("holding"));
    if (!table || (*table != modbus::Table::holding && *table != modbus::Table::input))
        fail("table is holding or input for a republished value");
    e.table = *table;
    const auto type = modbus::parse_value_type(config::get<std::string>(b.spec, "type").value_or("f32"));
    if (!type) fail("type is one of u16, i16, u32, i32, f32, u64, i64, f64");
    e.type = *type;
    const auto order = modbus::parse_word_order(config::get<std::string>(b.spec, "order").value_or("ABCD"));
    if (!order) fail("order is ABCD, CDAB, BADC or DCBA");
    e.order = *order;
    e.scale = config::get<double>(b.spec, "scale").value_or(1.0);
    e.offset = config::get<double>(b.spec, "offset").value_or(0.0);
    e.unit = config::get<std::string>(b.spec, "unit").value_or("");
    const auto unit = e.unit.empty() ? std::optional<units::Conversion>(units::Conversion{}) : units::to_si(e.unit);
    if (!unit) fail("unit '" + e.unit + "' has no SI conversion");
    Out out{parameter, static_cast<std::uint32_t>(map_.size()), std::nullopt, *unit};
    map_.push_back(e);
    if (auto health = config::get<std::int64_t>(b.spec, "health_address")) {
        modbus::MapEntry h;
        h.name = name + ".health";
        h.table = e.table;
        h.address = static_cast<std::uint16_t>(*health);
        h.type = modbus::ValueType::u16;
        out.health_entry = static_cast<std::uint32_t>(map_.size());
        map_.push_back(h);
    }
    if (by_parameter_.size() <= parameter) by_parameter_.resize(parameter + 1);
    by_parameter_[parameter].push_back(outputs_.size());
    outputs_.push_back(out);
}

void ModbusServerPort::start() {
    if (!open_) return;
    server_ = std::make_unique<modbus::ModbusServer>(map_);
    modbus::TcpServerSettings settings;
    settings.bind = bind_;
    settings.port = port_;
    if (auto started = server_->start_tcp(settings); !started)
        throw ConfigError(bus_->file, bus_->line, "bus '" + bus_->name + "': " + started.error());
}

void ModbusServerPort::publish(std::size_t parameter, const Decision& d, validate::Health health) {
    if (!server_ || parameter >= by_parameter_.size()) return;
    for (std::size_t i : by_parameter_[parameter]) {
        const Out& out = outputs_[i];
        if (server_->set(out.value_entry, out.unit.from_si(d.value))) ++counters_.values_set;
        else ++counters_.set_errors;
        if (out.health_entry) server_->set(*out.health_entry, static_cast<double>(health));
    }
}

modbus::ServerCounters ModbusServerPort::server_counters() const {
    return server_ ? server_->counters() : modbus::ServerCounters{};
}

std::string ModbusServerPort::describe() const {
    return "Modbus TCP server on " + bind_ + ":" + std::to_string(server_ ? server_->tcp_port() : port_) + ", " +
           std::to_string(map_.size()) + " registers entries";
}

}  // namespace hilgate::engine
