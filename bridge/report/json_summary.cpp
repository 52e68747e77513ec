#include <nlohmann/json.hpp>

#include "bridge/report/html_report.hpp"

namespace hilgate::report {

namespace {

nlohmann::json opt(const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json parameter_json(const ParameterData& p) {
    const auto& s = p.stats;
    return {{"name", p.info.name},
            {"model", p.info.model},
            {"sensor", p.info.sensor},
            {"unit", p.info.unit},
            {"gate_sigma", p.info.gate_sigma},
            {"samples", s.samples},
            {"budget_samples", s.counted},
            {"samples_in_faults", s.in_faults},
            {"samples_without_reference", s.no_reference},
            {"sent_while_silent", p.sent_while_silent},
            {"within_k_sigma", s.fraction(s.within_k)},
            {"within_1_sigma", s.fraction(s.within_1)},
            {"within_2_sigma", s.fraction(s.within_2)},
            {"within_3_sigma", s.fraction(s.within_3)},
            {"rms_residual_over_sigma", s.nrms()},
            {"mean_residual_over_sigma", s.mean_z()},
            {"rms_residual", s.rms_residual()},
            {"rms_sigma", s.rms_sigma()},
            {"health_transitions", p.transitions.size()},
            {"passed", p.passed},
            {"why", p.verdict_reason}};
}

}  // namespace

std::vector<SensorVerdict> sensor_verdicts(const RunData& run) {
    std::vector<SensorVerdict> out;
    for (const auto& p : run.parameters) {
        auto it =
            std::find_if(out.begin(), out.end(), [&](const auto& v) { return v.sensor == p.info.sensor; });
        if (it == out.end()) it = out.insert(out.end(), SensorVerdict{p.info.sensor});
        ++it->parameters;
        it->failed += !p.passed;
    }
    return out;
}

nlohmann::json json_summary(const RunData& run, const ReportOptions& options) {
    nlohmann::json j;
    j["bench"] = run.meta_or("bench", "");
    j["complete"] = run.meta_or("complete", "0") == "1";
    j["interrupted"] = run.meta_or("interrupted", "0") == "1";
    j["verdict"] = run.meta_or("verdict", "INCOMPLETE");
    j["end_s"] = run.t1_s;
    j["budget_criteria"] = {{"min_within_k_sigma", options.min_within_k},
                            {"max_rms_residual_over_sigma", options.max_nrms},
                            {"fault_grace_s", options.grace_s}};
    j["faults"] = nlohmann::json::array();
    for (const auto& o : run.outcomes)
        j["faults"].push_back({{"name", o.name},
                               {"type", o.type},
                               {"target", o.target},
                               {"parameter", o.parameter},
                               {"start_s", o.start_s},
                               {"end_s", opt(o.end_s)},
                               {"detected_s", opt(o.detected_s)},
                               {"time_to_detect_s", o.detected_s ? nlohmann::json(*o.detected_s - o.start_s)
                                                                 : nlohmann::json(nullptr)},
                               {"recovered_s", opt(o.recovered_s)},
                               {"reasons", o.reasons}});
    j["false_alarms"] = nlohmann::json::array();
    for (const auto& a : run.false_alarms)
        j["false_alarms"].push_back({{"parameter", a.from}, {"t_s", a.t_s}, {"reasons", a.reasons}});
    j["parameters"] = nlohmann::json::array();
    for (const auto& p : run.parameters) j["parameters"].push_back(parameter_json(p));
    j["sensors"] = nlohmann::json::array();
    bool budget_passed = true;
    for (const auto& v : sensor_verdicts(run)) {
        j["sensors"].push_back({{"sensor", v.sensor},
                                {"parameters", v.parameters},
                                {"failed", v.failed},
                                {"passed", v.failed == 0}});
        budget_passed = budget_passed && v.failed == 0;
    }
    j["error_budget_passed"] = budget_passed;
    j["counters"] = run.counters;
    return j;
}

}  // namespace hilgate::report
