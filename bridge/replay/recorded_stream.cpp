#include "bridge/replay/recorded_stream.hpp"

#include "bridge/config/toml_reader.hpp"
#include "drivers/arinc429/word.hpp"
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
    return {def, unit->scale * def->resolution(), def->min_interval_ms / 1000.0, def->max_interval_ms / 1000.0};
}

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
    for (std::size_t i = 0; i < config.parameters.size(); ++i) {
        const auto& p = config.parameters[i];
        if (!p.source) continue;
        for (std::size_t b = 0; b < config.buses.size(); ++b)
            if (config.buses[b].name == p.source->bus && config.buses[b].kind == config::BusKind::a429)
                encodings_[i] = a429_encoding(dbs_[b], *p.source);
    }
}

engine::Measurement RecordedStreams::measurement(const RecordedSample& s) const {
    engine::Measurement m;
    m.t_s = s.t_capture_s;
    m.value = s.measured;
    m.raw = s.raw;
    const StreamEncoding& e = encodings_[s.parameter];
    m.quantum = e.quantum_si;
    if (e.label) {  // the same reading of the word as the ARINC-429 port's
        const auto meaning = e.label->ssm[a429::ssm_of(s.raw)];
        m.status_valid = a429::ssm_valid(meaning);
        m.failure_declared = meaning == a429::SsmMeaning::failure_warning;
        m.parity_ok = a429::parity_ok(s.raw);
    }
    return m;
}

}  // namespace hilgate::replay
