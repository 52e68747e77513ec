#include "bridge/replay/recorded_stream.hpp"

#include <cmath>
#include <memory>

#include "bridge/config/toml_reader.hpp"
#include "bridge/engine/can_port.hpp"
#include "bridge/engine/modbus_client_port.hpp"
#include "drivers/arinc429/word.hpp"
#include "drivers/can/canaerospace.hpp"
#include "drivers/units.hpp"

namespace hilgate::replay {

namespace {

using config::ConfigError;

StreamEncoding a429_encoding(const a429::LabelDb& db, const config::Binding& b) {
    const auto label_text = config::get<std::string>(b.spec, "label");
    if (!label_text) throw ConfigError(b.file, b.line, "an a429 source needs label = \"203\"");
    const auto label = a429::parse_label(*label_text);
    if (!label) throw ConfigError(b.file, b.line, "label '" + *label_text + "' is not three octal digits");
    const auto* def = db.find(*label, config::get<std::string>(b.spec, "equipment").value_or(""));
    if (!def) throw ConfigError(b.file, b.line, "label " + *label_text + " is not in the label database");
    const auto unit = units::to_si(def->unit);
    if (!unit) throw ConfigError(b.file, b.line, "label " + *label_text + " has no SI conversion");
    return {def, unit->scale * def->resolution(), def->min_interval_ms / 1000.0,
            def->max_interval_ms / 1000.0};
}

// CAN and Modbus-client sources: the stream's intervals from the live port's bind_input (the same checks and
// defaults; a poll schedule is wall-clock time, scaled by the speed as the engine scales it).
class PortEncodings {
  public:
    explicit PortEncodings(const config::BridgeConfig& config) : config_(config) {
        for (std::size_t b = 0; b < config.buses.size(); ++b) {
            const auto& bus = config.buses[b];
            const auto index = static_cast<std::uint16_t>(b);
            if (bus.kind == config::BusKind::can)
                ports_.push_back(std::make_unique<engine::CanPort>(bus, index, false));
            else if (bus.kind == config::BusKind::modbus_client)
                ports_.push_back(std::make_unique<engine::ModbusClientPort>(bus, index, false));
            else
                ports_.push_back(nullptr);
        }
    }

    std::optional<StreamEncoding> encoding(std::size_t bus, std::size_t parameter) {
        if (!ports_[bus]) return std::nullopt;
        const auto& p = config_.parameters[parameter];
        auto intervals = ports_[bus]->bind_input(parameter, p, *p.source);
        if (intervals.wall_clock)
            intervals.min_s *= config_.bench.speed, intervals.max_s *= config_.bench.speed;
        StreamEncoding e;
        e.min_interval_s = intervals.min_s;
        e.max_interval_s = intervals.max_s;
        if (config_.buses[bus].kind == config::BusKind::can) {
            const auto& binding = *static_cast<const engine::CanPort&>(*ports_[bus]).input_binding(parameter);
            if (binding.dbc)
                e.quantum_si = binding.dbc->quantum_si;  // a DBC signal: always valid, one count
            else
                e.can = binding;
        } else {
            const auto& port = static_cast<const engine::ModbusClientPort&>(*ports_[bus]);
            e.quantum_si = port.input_quantum_si(parameter);
            e.poll_s = port.input_poll_period_s(parameter) * config_.bench.speed;
        }
        return e;
    }

  private:
    const config::BridgeConfig& config_;
    std::vector<std::unique_ptr<engine::BusPort>> ports_;  // by bus index; null for other kinds
};

}  // namespace

RecordedStreams::RecordedStreams(const config::BridgeConfig& config) {
    dbs_.reserve(config.buses.size());  // stable addresses: encodings point into them
    for (const auto& bus : config.buses) {
        if (bus.kind != config::BusKind::a429 || bus.labels_file.empty()) {
            dbs_.push_back(a429::LabelDb::builtin());
            continue;
        }
        auto db = a429::LabelDb::load(bus.labels_file);
        if (!db) throw ConfigError(db.error().source, db.error().line, db.error().message);
        dbs_.push_back(std::move(*db));
    }
    encodings_.resize(config.parameters.size());
    PortEncodings ports(config);
    for (std::size_t i = 0; i < config.parameters.size(); ++i) {
        const auto& p = config.parameters[i];
        if (!p.source) continue;
        for (std::size_t b = 0; b < config.buses.size(); ++b) {
            if (config.buses[b].name != p.source->bus) continue;
            if (config.buses[b].kind == config::BusKind::a429)
                encodings_[i] = a429_encoding(dbs_[b], *p.source);
            else if (auto e = ports.encoding(b, i))
                encodings_[i] = *e;
        }
    }
}

engine::Measurement RecordedStreams::measurement(const RecordedSample& s) const {
    engine::Measurement m;
    m.t_s = s.t_capture_s;
    m.value = s.measured;
    m.raw = s.raw;
    const StreamEncoding& e = encodings_[s.parameter];
    m.quantum = e.quantum_si;
    if (e.can)
        engine::apply_data_type(m, std::isnan(s.measured) ? engine::no_value_type(s.raw) : e.can->type,
                                e.can->unit);
    if (e.label) {  // the same reading of the word as the ARINC-429 port's
        const auto meaning = e.label->ssm[a429::ssm_of(s.raw)];
        m.status_valid = a429::ssm_valid(meaning);
        m.failure_declared = meaning == a429::SsmMeaning::failure_warning;
        m.parity_ok = a429::parity_ok(s.raw);
    }
    return m;
}

}  // namespace hilgate::replay
