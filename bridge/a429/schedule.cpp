#include "bridge/a429/schedule.hpp"

#include <toml++/toml.h>
#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "drivers/arinc429/codec.hpp"
#include "drivers/toml_value.hpp"

namespace hilgate::a429 {

double ValueSource::at(double t_s) const {
    switch (kind) {
        case SourceKind::constant:
            return value;
        case SourceKind::ramp:
            return from + (to - from) * std::fmod(t_s, period_s) / period_s;
        case SourceKind::sine:
            return offset + amplitude * std::sin(2 * std::numbers::pi * t_s / period_s +
                                                 phase_deg * std::numbers::pi / 180);
    }
    return value;
}
double ValueSource::lowest() const {
    return kind == SourceKind::constant ? value
           : kind == SourceKind::ramp   ? std::min(from, to)
                                        : offset - std::fabs(amplitude);
}
double ValueSource::highest() const {
    return kind == SourceKind::constant ? value
           : kind == SourceKind::ramp   ? std::max(from, to)
                                        : offset + std::fabs(amplitude);
}

namespace {

struct Where {
    std::string_view source;
    std::string error(const toml::node& node, const std::string& message) const {
        return std::string(source) + ":" + std::to_string(node.source().begin.line) + ": " + message;
    }
};

const std::set<std::string, std::less<>> kWordKeys{
    "label", "equipment", "sdi", "ssm",    "channel",   "rate_hz",   "period_ms", "source",
    "value", "from",      "to",  "offset", "amplitude", "phase_deg", "period_s",  "bad_parity_every"};

tl::expected<double, std::string> number(const toml::table& t, std::string_view key, const Where& at,
                                         std::optional<double> fallback = std::nullopt) {
    const toml::node* n = t.get(key);
    if (!n) {
        if (fallback) return *fallback;
        return tl::unexpected(at.error(t, "missing '" + std::string(key) + "'"));
    }
    if (auto v = n->value<double>()) return *v;
    return tl::unexpected(at.error(*n, "'" + std::string(key) + "' must be a number"));
}

tl::expected<ValueSource, std::string> parse_source(const toml::table& t, const Where& at) {
    ValueSource s;
    const std::string kind = t["source"].value_or(std::string("constant"));
    auto get = [&](std::string_view key, std::optional<double> fallback = std::nullopt) {
        return number(t, key, at, fallback);
    };
    if (kind == "constant") {
        auto v = get("value");
        if (!v) return tl::unexpected(v.error());
        s.value = *v;
        return s;
    }
    if (kind == "model")
        return tl::unexpected(
            at.error(t,
                     "source = \"model\" is not available yet: model outputs reach the "
                     "emulator with the bridge (`hilgate run`); use constant, ramp or sine"));
    auto period = get("period_s");
    if (!period) return tl::unexpected(period.error());
    if (*period <= 0) return tl::unexpected(at.error(t, "period_s must be positive"));
    s.period_s = *period;
    if (kind == "ramp") {
        auto from = get("from");
        auto to = get("to");
        if (!from) return tl::unexpected(from.error());
        if (!to) return tl::unexpected(to.error());
        s.kind = SourceKind::ramp;
        s.from = *from;
        s.to = *to;
        return s;
    }
    if (kind == "sine") {
        auto offset = get("offset", 0.0);
        auto amplitude = get("amplitude");
        auto phase = get("phase_deg", 0.0);
        if (!amplitude) return tl::unexpected(amplitude.error());
        s.kind = SourceKind::sine;
        s.offset = *offset;
        s.amplitude = *amplitude;
        s.phase_deg = *phase;
        return s;
    }
    return tl::unexpected(
        at.error(t, "source must be constant, ramp, sine (or model, later), not '" + kind + "'"));
}

tl::expected<unsigned, std::string> parse_ssm(const toml::node& n, const LabelDef& def, const Where& at) {
    if (auto code = toml_value<std::int64_t>(n)) {
        if (*code < 0 || *code > 3) return tl::unexpected(at.error(n, "ssm must be 0..3"));
        return static_cast<unsigned>(*code);
    }
    const auto name = n.value<std::string>();
    const auto meaning = name ? parse_ssm_meaning(*name) : std::nullopt;
    if (!meaning)
        return tl::unexpected(
            at.error(n, "ssm must be 0..3 or an SSM meaning (normal, no_computed_data, ...)"));
    for (unsigned code = 0; code < 4; ++code)
        if (def.ssm[code] == *meaning) return code;
    return tl::unexpected(
        at.error(n, "label " + format_label(def.label) + " has no SSM code meaning '" + *name + "'"));
}

tl::expected<ScheduledWord, std::string> parse_word_entry(const toml::table& t, const LabelDb& db,
                                                          std::string_view default_equipment,
                                                          const Where& at) {
    for (const auto& [key, node] : t)
        if (!kWordKeys.contains(key.str()))
            return tl::unexpected(at.error(node, "unknown key '" + std::string(key.str()) + "'"));
    ScheduledWord w;
    w.line = static_cast<int>(t.source().begin.line);
    const auto label_text = t["label"].value<std::string>();
    const auto label = label_text ? parse_label(*label_text) : std::nullopt;
    if (!label)
        return tl::unexpected(
            at.error(t, "label must be three octal digits as a string, e.g. label = \"203\""));
    const std::string equipment = t["equipment"].value_or(std::string(default_equipment));
    w.def = db.find(*label, equipment);
    if (!w.def)
        return tl::unexpected(at.error(t, "label " + *label_text +
                                              (equipment.empty() ? "" : " of equipment '" + equipment + "'") +
                                              " is not in the label database"));
    const auto sdi = t["sdi"].value_or(std::int64_t{0});
    if (sdi < 0 || sdi > 3 || (!w.def->has_sdi && sdi != 0))
        return tl::unexpected(
            at.error(t, w.def->has_sdi ? "sdi must be 0..3"
                                       : "label " + *label_text + " carries data in bits 9-10: no sdi"));
    w.sdi = static_cast<unsigned>(sdi);
    if (const toml::node* n = t.get("ssm")) {
        auto code = parse_ssm(*n, *w.def, at);
        if (!code) return tl::unexpected(code.error());
        w.ssm = *code;
    }
    const auto channel = t["channel"].value_or(std::int64_t{0});
    if (channel < 0 || channel > 25) return tl::unexpected(at.error(t, "channel must be 0..25"));
    w.channel = static_cast<std::uint8_t>(channel);
    if (t.contains("rate_hz") == t.contains("period_ms"))
        return tl::unexpected(at.error(t, "give exactly one of rate_hz, period_ms"));
    auto rate = t.contains("rate_hz") ? number(t, "rate_hz", at) : number(t, "period_ms", at);
    if (!rate) return tl::unexpected(rate.error());
    if (*rate <= 0) return tl::unexpected(at.error(t, "rate_hz / period_ms must be positive"));
    w.rate_hz = t.contains("rate_hz") ? *rate : 1000.0 / *rate;
    auto source = parse_source(t, at);
    if (!source) return tl::unexpected(source.error());
    w.source = *source;
    // The word must carry every value the source will produce; an out-of-range schedule is a config error.
    for (const double v : {w.source.lowest(), w.source.highest()})
        if (!encode(*w.def, v, w.sdi, w.ssm))
            return tl::unexpected(at.error(t, "value " + std::to_string(v) + " does not fit label " +
                                                  *label_text + " (" + std::to_string(w.def->min_value()) +
                                                  " .. " + std::to_string(w.def->max_value()) + " " +
                                                  w.def->unit + ") with this sdi/ssm"));
    const auto every = t["bad_parity_every"].value_or(std::int64_t{0});
    if (every < 0) return tl::unexpected(at.error(t, "bad_parity_every must be >= 0"));
    w.bad_parity_every = static_cast<unsigned>(every);
    return w;
}

}  // namespace

tl::expected<Schedule, std::string> parse_schedule(std::string_view toml_text, std::string_view source,
                                                   const LabelDb& db) {
    const Where at{source};
    toml::table root;
    try {
        root = toml::parse(toml_text, source);
    } catch (const toml::parse_error& e) {
        return tl::unexpected(std::string(source) + ":" + std::to_string(e.source().begin.line) + ": " +
                              std::string(e.description()));
    }
    for (const auto& [key, node] : root)
        if (key.str() != "word" && key.str() != "equipment")
            return tl::unexpected(at.error(
                node, "unknown key '" + std::string(key.str()) + "' (expected equipment, [[word]])"));
    const std::string equipment = root["equipment"].value_or(std::string());
    const toml::array* words = root["word"].as_array();
    if (!words || words->empty()) return tl::unexpected(std::string(source) + ":1: no [[word]] entries");
    Schedule schedule;
    for (const auto& node : *words) {
        const toml::table* t = node.as_table();
        if (!t) return tl::unexpected(at.error(node, "word must be a table ([[word]])"));
        auto w = parse_word_entry(*t, db, equipment, at);
        if (!w) return tl::unexpected(w.error());
        schedule.words.push_back(*w);
    }
    return schedule;
}

tl::expected<Schedule, std::string> load_schedule(const std::string& path, const LabelDb& db) {
    std::ifstream in(path);
    if (!in) return tl::unexpected(path + ":0: cannot open schedule file");
    std::stringstream text;
    text << in.rdbuf();
    return parse_schedule(text.str(), path, db);
}

ScheduleRunner::ScheduleRunner(const Schedule& schedule)
    : schedule_(schedule), next_s_(schedule.words.size(), 0.0), sent_(schedule.words.size(), 0) {}

std::size_t ScheduleRunner::earliest() const {
    std::size_t best = kNone;
    for (std::size_t i = 0; i < next_s_.size(); ++i)
        if (best == kNone || next_s_[i] < next_s_[best]) best = i;
    return best;
}

double ScheduleRunner::next_due_s() const {
    const std::size_t i = earliest();
    return i == kNone ? 1e300 : next_s_[i];
}

std::optional<ReceivedWord> ScheduleRunner::make(std::size_t i) {
    const ScheduledWord& entry = schedule_.words[i];
    const double t_s = next_s_[i];
    auto word = encode(*entry.def, entry.source.at(t_s), entry.sdi, entry.ssm);
    if (!word) {
        ++counters_.encode_errors;
        return std::nullopt;
    }
    Word w = *word;
    if (entry.bad_parity_every && (sent_[i] + 1) % entry.bad_parity_every == 0) {
        w ^= 0x80000000u;
        ++counters_.bad_parity;
    }
    ++counters_.words;
    return ReceivedWord{w, entry.channel, static_cast<std::uint32_t>(std::llround(t_s * 1e6)) & 0x7FFFFFFFu};
}

}  // namespace hilgate::a429
