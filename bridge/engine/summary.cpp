#include "bridge/engine/summary.hpp"

#include <cmath>
#include <fmt/format.h>

namespace hilgate::engine {

using validate::Health;

bool Summary::passed() const {
    for (const auto& f : faults)
        if (!f.detected_s && !f.open) return false;
    return false_alarms.empty() && faults_without_parameter.empty();
}

bool Summary::complete() const {
    for (const auto& f : faults)
        if (f.open) return false;
    return not_reached.empty();
}

void Summary::stopped_early() {
    for (auto& f : faults) f.open = !f.detected_s && end_s < f.fault.end_s;
}

std::string_view Summary::verdict() const { return !passed() ? "FAIL" : complete() ? "PASS" : "INCOMPLETE"; }

std::string Summary::text() const {
    std::string out = "Faults injected and detected:\n";
    if (faults.empty()) out += "  (no faults in this run)\n";
    for (const auto& f : faults) {
        const std::string window = std::isinf(f.fault.end_s) ? fmt::format("from {:.1f} s", f.fault.start_s)
                                                             : fmt::format("{:.1f}-{:.1f} s", f.fault.start_s, f.fault.end_s);
        if (f.detected_s) {
            out += fmt::format("  DETECTED  {:<22} {:<8} on {:<24} {:<14} after {:6.2f} s ({})", f.fault.name, f.fault.type,
                               f.parameter, window, *f.detected_s - f.fault.start_s, f.reasons);
            out += f.recovered_s ? fmt::format(", recovered at {:.1f} s\n", *f.recovered_s) : "\n";
        } else {
            out += fmt::format("  {:<9} {:<22} {:<8} on {:<24} {:<14}{}\n", f.open ? "OPEN" : "MISSED", f.fault.name,
                               f.fault.type, f.parameter, window, f.open ? " (the run ended inside its window)" : "");
        }
    }
    for (const auto& w : not_reached)
        out += fmt::format("  NOT RUN   {:<22} {:<8} {}, after the run ended at {:.1f} s\n", w.name, w.type,
                           std::isinf(w.start_s) ? "waits for its trigger" : fmt::format("starts at {:.1f} s", w.start_s),
                           end_s);
    for (const auto& t : faults_without_parameter) out += "  UNCHECKED " + t + ": no parameter validates this output\n";
    out += fmt::format("False alarms (FAILED with no fault): {}\n", false_alarms.size());
    for (const auto& a : false_alarms) out += fmt::format("  {} at {:.2f} s ({})\n", a.parameter, a.t_s, a.reasons);
    out += fmt::format("Suspect episodes that cleared by themselves: {}\n", suspect_events);
    out += fmt::format("VERDICT: {}\n", verdict());
    if (verdict() == "INCOMPLETE") out += "  (nothing failed, but the campaign did not finish: run it to its end)\n";
    return out;
}

Summary summarise(const std::vector<FaultWindow>& windows, const std::vector<HealthEvent>& events,
                  const std::vector<std::string>& parameter_models, const std::vector<std::string>& parameter_names,
                  double end_s, double grace_s) {
    Summary s;
    s.end_s = end_s;
    const auto explained = [&](std::size_t parameter, double t) {
        for (const auto& w : windows)
            if (w.target == parameter_models[parameter] && t >= w.start_s && t <= w.end_s + grace_s) return true;
        return false;
    };
    for (const auto& w : windows) {
        if (w.start_s > end_s) {  // scheduled after the run ended
            s.not_reached.push_back(w);
            continue;
        }
        bool any = false;
        for (std::size_t p = 0; p < parameter_models.size(); ++p) {
            if (parameter_models[p] != w.target) continue;
            any = true;
            FaultOutcome o{w, parameter_names[p], std::nullopt, std::nullopt, ""};
            for (const auto& e : events) {
                if (e.parameter != p) continue;
                const auto& t = e.transition;
                if (!o.detected_s && t.to == Health::failed && t.t_s >= w.start_s && t.t_s <= w.end_s + grace_s) {
                    o.detected_s = t.t_s;
                    o.reasons = validate::reasons_text(t.reasons);
                }
                if (o.detected_s && !o.recovered_s && t.to == Health::ok && t.t_s >= w.end_s) o.recovered_s = t.t_s;
            }
            s.faults.push_back(std::move(o));
        }
        if (!any) s.faults_without_parameter.push_back(w.name + " (" + w.target + ")");
    }
    std::vector<bool> suspect(parameter_models.size(), false);
    for (const auto& e : events) {
        const auto& t = e.transition;
        if (t.to == Health::failed && !explained(e.parameter, t.t_s))
            s.false_alarms.push_back({parameter_names[e.parameter], t.t_s, validate::reasons_text(t.reasons)});
        if (t.to == Health::suspect) suspect[e.parameter] = true;
        if (t.from == Health::suspect && t.to == Health::ok && suspect[e.parameter]) ++s.suspect_events;
        if (t.to != Health::suspect) suspect[e.parameter] = false;
    }
    return s;
}

Summary summarise(const std::vector<FaultWindow>& windows, const std::vector<HealthEvent>& events,
                  const std::vector<config::ParameterConfig>& parameters, double end_s) {
    std::vector<std::string> models, names;
    for (const auto& p : parameters) models.push_back(p.model), names.push_back(p.name);
    return summarise(windows, events, models, names, end_s, kRecoveryGraceS);
}

}  // namespace hilgate::engine
