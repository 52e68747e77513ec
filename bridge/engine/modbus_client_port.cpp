#include "bridge/engine/modbus_client_port.hpp"

#include <sys/epoll.h>
#include <cmath>

#include "bridge/config/toml_reader.hpp"
#include "bridge/engine/modbus_binding.hpp"

namespace hilgate::engine {

using config::ConfigError;

namespace {

modbus::Link link_of(const config::BusConfig& bus) {
    const auto& x = bus.extra;
    const auto device = config::get<std::string>(x, "device");
    const auto host = config::get<std::string>(x, "host");
    if (device.has_value() == host.has_value())
        throw ConfigError(bus.file, bus.line,
                          "a modbus-client bus needs host (TCP) or device (RTU), not both");
    if (host) {
        const auto port = config::get<std::int64_t>(x, "port").value_or(502);
        if (port < 1 || port > 65535) throw ConfigError(bus.file, bus.line, "port must be 1..65535");
        return modbus::TcpEndpoint{*host, static_cast<int>(port)};
    }
    modbus::SerialLine line;
    line.device = *device;
    line.baud = static_cast<int>(config::get<std::int64_t>(x, "baud").value_or(line.baud));
    const auto parity = config::get<std::string>(x, "parity").value_or("E");
    if (parity != "N" && parity != "E" && parity != "O")
        throw ConfigError(bus.file, bus.line, "parity is N, E or O");
    line.parity = parity[0];
    line.data_bits = static_cast<int>(config::get<std::int64_t>(x, "data_bits").value_or(8));
    line.stop_bits = static_cast<int>(config::get<std::int64_t>(x, "stop_bits").value_or(1));
    line.rs485 = config::get<bool>(x, "rs485").value_or(false);
    return line;
}

std::uint32_t positive_ms(const config::BusConfig& bus, std::string_view key, std::uint32_t fallback) {
    const auto v = config::get<std::int64_t>(bus.extra, key).value_or(fallback);
    if (v < 1 || v > 600'000) throw ConfigError(bus.file, bus.line, std::string(key) + " must be 1..600000");
    return static_cast<std::uint32_t>(v);
}

}  // namespace

ModbusClientPort::ModbusClientPort(const config::BusConfig& bus, std::uint16_t index, bool open_devices)
    : BusPort(bus, index), open_(open_devices) {
    config::check_table_keys(bus.extra, {"bus.modbus-client"});
    device_.name = bus.name;
    device_.link = link_of(bus);
    device_.slave = static_cast<int>(config::get<std::int64_t>(bus.extra, "slave").value_or(1));
    if (device_.slave < 0 || device_.slave > 247) throw ConfigError(bus.file, bus.line, "slave is 0..247");
    device_.period_ms = positive_ms(bus, "period_ms", 100);
    device_.response_timeout_ms = positive_ms(bus, "response_timeout_ms", 500);
    device_.retries = static_cast<int>(config::get<std::int64_t>(bus.extra, "retries").value_or(1));
    device_.stale_after = static_cast<int>(config::get<std::int64_t>(bus.extra, "stale_after").value_or(3));
    if (bus.emulate && !std::holds_alternative<modbus::TcpEndpoint>(device_.link))
        throw ConfigError(bus.file, bus.line, "an emulated modbus-client bus is a TCP device (host, port)");
}

ModbusClientPort::~ModbusClientPort() {
    if (poller_) poller_->stop();
    if (device_server_) device_server_->stop();
}

Intervals ModbusClientPort::bind_input(std::size_t parameter, const config::ParameterConfig& p,
                                       const config::Binding& b) {
    config::check_table_keys(b.spec, {"binding.modbus-client.source"});
    auto [e, unit] = register_binding(
        b, p.name,
        {modbus::Table::holding, modbus::Table::input, modbus::Table::coil, modbus::Table::discrete});
    if (auto period = config::get<std::int64_t>(b.spec, "period_ms")) {
        if (*period < 1) throw ConfigError(b.file, b.line, "period_ms must be positive");
        e.period_ms = static_cast<std::uint32_t>(*period);
    }
    const double period_s = (e.period_ms ? e.period_ms : device_.period_ms) * 1e-3;
    if (input_entry_.size() <= parameter) input_entry_.resize(parameter + 1);
    input_entry_[parameter] = static_cast<std::uint32_t>(device_.map.size());
    const bool floating = e.type == modbus::ValueType::f32 || e.type == modbus::ValueType::f64;
    entries_.push_back({parameter, unit, false, floating ? 0.0 : unit.scale * e.scale});
    device_.map.push_back(std::move(e));
    // A stream is stale after three poll periods (wall-clock time) without an answer.
    return {0.0, 3.0 * period_s, true, true};
}

void ModbusClientPort::bind_output(std::size_t parameter, const config::ParameterConfig& p,
                                   const config::Binding& b) {
    config::check_table_keys(b.spec, {"binding.modbus-client.publish"});
    auto [e, unit] = register_binding(b, p.name + ".set", {modbus::Table::holding, modbus::Table::coil});
    e.period_ms = 0;
    if (output_entry_.size() <= parameter) output_entry_.resize(parameter + 1);
    output_entry_[parameter] = static_cast<std::uint32_t>(device_.map.size());
    device_.map.push_back(std::move(e));
    entries_.push_back({parameter, unit, true});
}

void ModbusClientPort::start() {
    if (!open_) return;
    const auto fail = [&](const std::string& m) {
        throw ConfigError(config().file, config().line, "bus '" + config().name + "': " + m);
    };
    if (emulated()) {
        const auto& tcp = std::get<modbus::TcpEndpoint>(device_.link);
        device_server_ = std::make_unique<modbus::ModbusServer>(device_.map);
        modbus::TcpServerSettings s;
        s.bind = tcp.host;
        s.port = tcp.port;
        if (auto started = device_server_->start_tcp(s); !started)
            fail("emulated device: " + started.error());
    }
    poller_ = std::make_unique<modbus::ModbusPoller>();
    auto id = poller_->add_device(device_);
    if (!id) fail(id.error());
    device_id_ = *id;
    emulated_set_.assign(device_.map.size(), false);
    emulated_missing_ = 0;
    for (const auto& e : entries_) emulated_missing_ += emulated() && !e.output;
    if (emulated_missing_ == 0) poller_->start();
}

void ModbusClientPort::stop() {
    if (!poller_) return;
    poller_->stop();
    // What the poller completed after the loop's last read is counted, not delivered: the run is over, and
    // values_in + failed_polls + unread_at_stop then account for every register result.
    poller_->drain([&](const modbus::PollResult& r) {
        if (r.entry < entries_.size() && !entries_[r.entry].output) ++counters_.unread_at_stop;
    });
}

void ModbusClientPort::attach(EventLoop& loop, PortHost& host) {
    host_ = &host;
    if (poller_) loop.add(poller_->fd(), EPOLLIN, [this](std::uint32_t) { on_readable(); });
}

void ModbusClientPort::on_readable() {
    const double now_s = host_->clock_s();
    const std::int64_t now_ns = monotonic_ns();
    poller_->drain([&](const modbus::PollResult& r) {
        if (r.entry >= entries_.size() || entries_[r.entry].output) return;
        if (r.status != modbus::Status::ok) {
            ++counters_.failed_polls;  // no value: the stream goes stale, the device counters say why
            return;
        }
        ++counters_.values_in;
        const Entry& e = entries_[r.entry];
        Measurement m;
        const double age_s = std::max(0.0, static_cast<double>(now_ns - r.t_capture_ns) * 1e-9);
        m.t_s = std::max(0.0, now_s - age_s * host_->speed());
        m.value = e.unit.to_si(r.value);
        m.quantum = e.quantum_si;
        if (std::isfinite(r.value) && std::abs(r.value) < 4e9)
            m.raw = static_cast<std::uint32_t>(static_cast<std::int64_t>(r.value));
        host_->on_measurement(e.parameter, m);
    });
}

void ModbusClientPort::publish(std::size_t parameter, const Decision& d, validate::Health) {
    if (!poller_ || parameter >= output_entry_.size() || !output_entry_[parameter] ||
        d.status != PublishStatus::normal)
        return;
    const std::uint32_t i = *output_entry_[parameter];
    if (poller_->write(device_id_, device_.map[i].name, entries_[i].unit.from_si(d.value)))
        ++counters_.writes;
    else
        ++counters_.write_errors;
}

void ModbusClientPort::emulate(std::size_t parameter, double, double value_si, const WordFault& fault) {
    if (!device_server_ || parameter >= input_entry_.size() || !input_entry_[parameter] || fault.drop) return;
    const std::uint32_t i = *input_entry_[parameter];
    if (!device_server_->set(i, entries_[i].unit.from_si(value_si))) return;
    ++counters_.emulated_out;
    if (emulated_missing_ > 0 && !emulated_set_[i]) {
        emulated_set_[i] = true;
        if (--emulated_missing_ == 0) poller_->start();
    }
}

modbus::DeviceCounters ModbusClientPort::device_counters() const {
    return poller_ ? poller_->counters(device_id_) : modbus::DeviceCounters{};
}

std::string ModbusClientPort::describe() const {
    return "Modbus device " + modbus::describe(device_.link) + " slave " + std::to_string(device_.slave) +
           ", " + std::to_string(device_.map.size()) + " registers polled every " +
           std::to_string(device_.period_ms) + " ms" + (emulated() ? ", emulated device" : "");
}

void ModbusClientPort::counters(std::vector<NamedCounter>& out) const {
    const auto d = device_counters();
    out.insert(out.end(), {{"values_in", counters_.values_in},
                           {"writes", counters_.writes},
                           {"failed_polls", counters_.failed_polls},
                           {"unread_at_stop", counters_.unread_at_stop},
                           {"polls", d.polls},
                           {"ok", d.ok},
                           {"exceptions", d.exceptions},
                           {"timeouts", d.timeouts},
                           {"crc_errors", d.crc_errors},
                           {"other_errors", d.other_errors},
                           {"connect_failures", d.connect_failures},
                           {"reconnects", d.reconnects},
                           {"queue_dropped", d.queue_dropped},
                           {"write_errors", counters_.write_errors},
                           {"emulated_out", counters_.emulated_out},
                           {"stale", d.stale ? 1u : 0u}});
}

}  // namespace hilgate::engine
