#include "bridge/engine/status_view.hpp"

#include <fmt/format.h>

#include "bridge/engine/engine.hpp"
#include "bridge/validate/ground_distance.hpp"

namespace hilgate::engine {

namespace {
const char* colour(validate::Health h) {
    switch (h) {
        case validate::Health::ok: return "\x1b[32m";
        case validate::Health::suspect: return "\x1b[33m";
        case validate::Health::failed: return "\x1b[31m";
    }
    return "";
}
// The latitude a position parameter's metres are taken at: its own reference, or its sensor's latitude.
std::optional<double> latitude_of(const Engine& e, const Channel& c) {
    const auto axis = validate::position_axis(c.config().model);
    if (axis == validate::PositionAxis::latitude) return c.last_expected();
    if (axis != validate::PositionAxis::longitude) return std::nullopt;
    const std::string model = validate::latitude_model_of(c.config().model);
    for (const auto& other : e.channels())
        if (other.config().model == model) return other.last_expected();
    return std::nullopt;
}
}  // namespace

std::string status_table(const Engine& e) {
    std::string out = fmt::format("\x1b[1mhilgate  bench {}  t = {:8.1f} s", e.config().bench.name, e.now_s());
    if (e.config().bench.duration_s > 0) out += fmt::format(" / {:.0f} s", e.config().bench.duration_s);
    out += fmt::format("   model steps {}  late ticks {}  held for buses {}\x1b[0m\n\n", e.model_steps(), e.late_ticks(),
                       e.held_ticks());
    out += fmt::format("{:<26} {:>12} {:>12} {:>10} {:>8} {:>9} {:>8}  {:<8} {}\n", "parameter", "measured",
                       "reference", "residual", "sigma", "ratio", "samples", "health", "why / out");
    for (const auto& c : e.channels()) {
        const auto& v = c.validator();
        const auto& d = c.last_decision();
        std::string why = validate::reasons_text(v.reasons());
        if (d.substituted) why += std::string(why.empty() ? "" : " ") + (d.fused ? "fused" : "substituted");
        const auto axis = validate::position_axis(c.config().model);
        const auto latitude = latitude_of(e, c);
        const auto residual = validate::metres_text(axis, latitude, v.residual(), 10);
        const auto sigma = validate::metres_text(axis, latitude, c.last_sigma(), 8);
        const int digits = axis == validate::PositionAxis::none ? 3 : 6;  // 0.001 deg of latitude is 111 m
        const int fallback_digits = axis == validate::PositionAxis::none ? 3 : 7;  // no latitude: degrees
        out += fmt::format("{:<26} {:>12.{}f} {:>12.{}f} {:>10} {:>8} {:>9.3f} {:>8}  {}{:<8}\x1b[0m {}\n",
                           c.config().name, c.last_measured(), digits, c.last_expected(), digits,
                           residual ? *residual : fmt::format("{:.{}f}", v.residual(), fallback_digits),
                           sigma ? *sigma : fmt::format("{:.{}f}", c.last_sigma(), fallback_digits), v.filtered_ratio(),
                           v.counters().samples, colour(v.health()), validate::to_string(v.health()), why);
    }
    out += "\n";
    std::vector<NamedCounter> counters;
    for (const auto& p : e.ports()) {
        counters.clear();
        p->counters(counters);
        out += fmt::format("{:<14} {:<14}", p->config().name, config::to_string(p->config().kind));
        // The first two counters always (the traffic); the rest only when they count something.
        for (std::size_t i = 0; i < counters.size(); ++i)
            if (i < 2 || counters[i].value != 0) out += fmt::format(" {} {}", counters[i].name, counters[i].value);
        out += "\n";
    }
    for (const auto& d : e.stimuli().devices()) {
        out += fmt::format("{:<14} {:<14} {}", d.config->name, "stimulus", stimulus::to_string(d.state));
        for (std::size_t i = 0; i < d.quantities.size(); ++i) {
            const auto& q = d.quantities[i];
            const auto& pq = d.config->profile.quantities[d.config->quantities[i].profile_index];
            out += fmt::format("  {} {:.1f} -> {:.1f} {} {}", pq.name, pq.to_si.from_si(q.commanded_si),
                               pq.to_si.from_si(q.actual_si), pq.unit, stimulus::to_string(q.settle));
        }
        if (d.worker)
            for (const auto& c : stimulus::named_counters(d.worker->counters()))
                if (c.name == "cycles" || c.value != 0) out += fmt::format(" {} {}", c.name, c.value);
        out += "\n";
    }
    return out;
}

std::string status_line(const Engine& e) {
    std::size_t ok = 0, suspect = 0, failed = 0;
    for (const auto& c : e.channels()) {
        switch (c.validator().health()) {
            case validate::Health::ok: ++ok; break;
            case validate::Health::suspect: ++suspect; break;
            case validate::Health::failed: ++failed; break;
        }
    }
    // Traffic: the first two counters of every bus are what it received and sent.
    std::uint64_t in = 0, out = 0;
    std::vector<NamedCounter> counters;
    for (const auto& p : e.ports()) {
        counters.clear();
        p->counters(counters);
        if (counters.size() >= 2) in += counters[0].value, out += counters[1].value;
    }
    return fmt::format("t={:7.1f}s  parameters OK {} SUSPECT {} FAILED {}  frames in {} out {}", e.now_s(), ok, suspect,
                       failed, in, out);
}

std::string substitutions_text(const Engine& e) {
    std::string out;
    for (const auto& c : e.channels()) {
        if (c.substituted() == 0) continue;
        out += fmt::format("  {:<26} {:>7} substitutes, {:>7} fused from the other sensors, {:>7} from the reference\n",
                           c.config().name, c.substituted(), c.fused(), c.substituted() - c.fused());
    }
    return out.empty() ? out : "Substituted while FAILED (stale substitutes keep the stream's rate):\n" + out;
}

}  // namespace hilgate::engine
