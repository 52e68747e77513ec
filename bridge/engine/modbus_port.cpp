#include "bridge/engine/modbus_port.hpp"

#include "bridge/config/toml_reader.hpp"
#include "bridge/engine/modbus_binding.hpp"

namespace hilgate::engine {

using config::ConfigError;

ModbusServerPort::ModbusServerPort(const config::BusConfig& bus, std::uint16_t index, bool open_devices)
    : BusPort(bus, index), open_(open_devices) {
    config::check_table_keys(bus.extra, {"bus.modbus-server"});
    bind_ = config::get<std::string>(bus.extra, "bind").value_or(bind_);
    port_ = static_cast<int>(config::get<std::int64_t>(bus.extra, "port").value_or(port_));
    if (port_ < 0 || port_ > 65535) throw ConfigError(bus.file, bus.line, "port must be 0..65535");
}

ModbusServerPort::~ModbusServerPort() {
    if (server_) server_->stop();
}

void ModbusServerPort::bind_output(std::size_t parameter, const config::ParameterConfig& p, const config::Binding& b) {
    const std::string& name = p.name;
    config::check_table_keys(b.spec, {"binding.modbus-server.publish"});
    auto [e, unit] = register_binding(b, name, {modbus::Table::holding, modbus::Table::input});
    Out out{parameter, static_cast<std::uint32_t>(map_.size()), std::nullopt, unit};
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
        throw ConfigError(config().file, config().line, "bus '" + config().name + "': " + started.error());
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

void ModbusServerPort::counters(std::vector<NamedCounter>& out) const {
    const auto c = server_counters();
    out.insert(out.end(), {{"requests", c.requests},
                           {"values_set", counters_.values_set},
                           {"set_errors", counters_.set_errors},
                           {"exceptions", c.exceptions},
                           {"bad_frames", c.bad_frames},
                           {"clients_now", c.clients_now}});
}

std::string ModbusServerPort::describe() const {
    return "Modbus TCP server on " + bind_ + ":" + std::to_string(server_ ? server_->tcp_port() : port_) + ", " +
           std::to_string(map_.size()) + " register entries";
}

}  // namespace hilgate::engine
