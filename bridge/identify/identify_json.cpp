// The --json contract and the emitted [[sensor]] block. Every number goes through num(): a value that is not
// finite becomes null, so the JSON never holds a NaN.
#include <fmt/format.h>

#include <cmath>
#include <map>

#include "bridge/identify/identify.hpp"
#include "bridge/identify/quantities.hpp"

namespace hilgate::identify {
namespace {

using nlohmann::json;

json num(double v) {
    return std::isfinite(v) ? json(v) : json(nullptr);
}

json est(const Estimate& e) {
    return {{"value", num(e.value)},
            {"std_error", num(e.std_error)},
            {"ci_low", num(e.ci_low)},
            {"ci_high", num(e.ci_high)}};
}
json est(const std::optional<Estimate>& e) {
    return e ? est(*e) : json(nullptr);
}
json opt(const std::optional<double>& v) {
    return v ? num(*v) : json(nullptr);
}

json dynamics_json(const Dynamics& d) {
    json j{{"order", d.order},
           {"identifiable", d.identifiable},
           {"reason", d.identifiable ? json(nullptr) : json(d.reason)},
           {"time_constant_s", est(d.time_constant_s)},
           {"omega_radps", est(d.omega_radps)},
           {"zeta", est(d.zeta)},
           {"delay_s", d.identifiable ? est(d.delay_s) : json(nullptr)},
           {"fit_percent", num(d.fit_percent)},
           {"residual_sigma", num(d.residual_sigma)},
           {"step_check", nullptr}};
    if (d.step)
        j["step_check"] = {{"t_step_s", num(d.step->t_step_s)},
                           {"amplitude", num(d.step->amplitude)},
                           {"overshoot", opt(d.step->overshoot)},
                           {"peak_time_s", opt(d.step->peak_time_s)},
                           {"zeta", opt(d.step->zeta)},
                           {"omega_radps", opt(d.step->omega_radps)},
                           {"time_constant_s", opt(d.step->time_constant_s)}};
    return j;
}

json term_json(const std::optional<AllanTerm>& t, std::string_view unit, std::string_view kind) {
    if (!t) return nullptr;
    json j{{"value", num(t->value)},
           {"read_tau_s", num(t->read_tau_s)},
           {"read_adev", num(t->read_adev)},
           {"fit_from_s", num(t->fit_from_s)},
           {"fit_to_s", num(t->fit_to_s)}};
    // Units both ways: N in unit/sqrt(Hz) = unit*sqrt(s) and unit*sqrt(h); K in unit*sqrt(Hz) and
    // unit/sqrt(h).
    if (kind == "N") {
        j["unit"] = fmt::format("{}/sqrt(Hz)", unit);
        j["per_sqrt_h"] = {{"value", num(t->value / 60)}, {"unit", fmt::format("{}*sqrt(h)", unit)}};
    } else if (kind == "K") {
        j["unit"] = fmt::format("{}*sqrt(Hz)", unit);
        j["per_sqrt_h"] = {{"value", num(t->value * 60)}, {"unit", fmt::format("{}/sqrt(h)", unit)}};
    } else {
        j["unit"] = kind == "R" ? fmt::format("{}/s", unit) : std::string(unit);
    }
    return j;
}

json allan_json(const OutputReport& r) {
    json j{{"input", r.spec.raw ? "raw" : "error"},
           {"tau_s", json::array()},
           {"adev", json::array()},
           {"ci_low", json::array()},
           {"ci_high", json::array()},
           {"n", json::array()}};
    for (const auto& p : r.allan) {
        j["tau_s"].push_back(num(p.tau_s));
        j["adev"].push_back(num(p.adev));
        j["ci_low"].push_back(num(p.ci_low));
        j["ci_high"].push_back(num(p.ci_high));
        j["n"].push_back(p.n);
    }
    const std::string& u = r.spec.unit;
    j["terms"] = {{"quantisation", term_json(r.terms.quantisation, u, "Q")},
                  {"white", term_json(r.terms.white, u, "N")},
                  {"bias_instability", term_json(r.terms.bias_instability, u, "B")},
                  {"random_walk", term_json(r.terms.random_walk, u, "K")},
                  {"rate_ramp", term_json(r.terms.rate_ramp, u, "R")}};
    return j;
}

json errors_json(const OutputReport& r) {
    const ErrorModel& e = r.errors;
    json j{{"bias", est(e.bias)},
           {"scale_factor", est(e.scale_factor)},
           {"mean_error", num(e.mean_error)},
           {"white_sigma", est(e.white_sigma)},
           {"gauss_markov", nullptr},
           {"random_walk", term_json(r.terms.random_walk, r.spec.unit, "K")},
           {"sigma_vs_truth", nullptr}};
    if (e.gm_sigma && e.gm_tau_s)
        j["gauss_markov"] = {{"sigma", est(e.gm_sigma)}, {"tau_s", est(e.gm_tau_s)}};
    if (e.sigma_vs_truth) {
        const auto& f = *e.sigma_vs_truth;
        json c = json::array();
        for (const auto& k : f.coeff) c.push_back(est(k));
        json centre = json::array(), sigma = json::array();
        for (double v : f.centre) centre.push_back(num(v));
        for (double v : f.sigma) sigma.push_back(num(v));
        j["sigma_vs_truth"] = {{"x_scale", num(r.spec.keys ? r.spec.keys->x_scale : 1.0)},
                               {"centre", centre},
                               {"sigma", sigma},
                               {"count", f.count},
                               {"coefficients", c}};
    }
    return j;
}

json grade_json(const Grade& g) {
    json range = nullptr;
    if (g.range_lo && g.range_hi) range = json::array({num(*g.range_lo), num(*g.range_hi)});
    return {{"parameter", g.parameter},    {"quantity", g.quantity}, {"value", num(g.value)},
            {"expected", opt(g.expected)}, {"range", range},         {"verdict", to_string(g.verdict)},
            {"margin", num(g.margin)},     {"against", g.against},   {"source", g.source}};
}

}  // namespace

json to_json(const OutputReport& r) {
    json grades = json::array();
    for (const auto& g : r.grades) grades.push_back(grade_json(g));
    return {{"sensor", r.spec.sensor},
            {"output", r.spec.output},
            {"type", r.spec.type.empty() ? json(nullptr) : json(r.spec.type)},
            {"unit", r.spec.unit},
            {"samples", r.samples},
            {"sample_interval_s", num(r.ts)},
            {"dynamics", dynamics_json(r.dynamics)},
            {"errors", errors_json(r)},
            {"allan", allan_json(r)},
            {"grade", grades},
            {"warnings", r.warnings}};
}

std::string model_toml(const std::string& sensor, const std::string& type, const models::Params& given,
                       const std::vector<OutputReport>& reports) {
    std::map<std::string, double> keys(given.begin(), given.end());
    std::map<std::string, std::string> from;
    for (const auto& r : reports)
        for (const auto& q : quantities(r))
            if (!q.key.empty() && std::isfinite(q.estimate.value)) {
                keys[q.key] = q.name == "noise_percent" || q.name == "bias_percent"
                                  ? std::abs(q.estimate.value)
                                  : q.estimate.value;
                from[q.key] = r.spec.output;
            }
    std::string out = fmt::format("[[sensor]]\nname = \"{}\"\ntype = \"{}\"\n", sensor, type);
    for (const auto& [key, value] : keys)
        out += fmt::format("{} = {:.6g}{}\n", key, value,
                           from.count(key) ? fmt::format("  # identified from {}", from[key]) : "");
    return out;
}

}  // namespace hilgate::identify
