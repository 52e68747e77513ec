#include <fstream>

#include "bridge/campaign/campaign_outputs.hpp"

namespace hilgate::campaign {

namespace {

nlohmann::json optional_json(const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json();
}

std::optional<double> optional_of(const nlohmann::json& j, const char* key) {
    if (!j.contains(key) || j[key].is_null()) return std::nullopt;
    return j[key].get<double>();
}

nlohmann::json row_json(const RowResult& row) {
    return {{"classname", row.classname},
            {"suite", row.suite},
            {"label", row.label},
            {"target", row.spec->target},
            {"type", row.spec->type},
            {"magnitude_key", row.spec->magnitude_key},
            {"magnitude", row.spec->magnitude},
            {"start_s", row.spec->start_s},
            {"cells", row.cells},
            {"run", row.run},
            {"errors", row.errors},
            {"detected", row.detected},
            {"p_detect", row.p_detect},
            {"p_false_alarm", row.p_false_alarm},
            {"ttd_s", row.ttd_s},
            {"median_ttd_s", optional_json(row.median_ttd_s())},
            {"max_ttd_s", optional_json(row.max_ttd_s())},
            {"acceptance",
             {{"max_ttd_s", row.spec->acceptance.max_ttd_s},
              {"false_alarms", row.spec->acceptance.false_alarms},
              {"p_detect", row.spec->acceptance.p_detect}}},
            {"passed", row.passed},
            {"message", row.message}};
}

nlohmann::json search_json(const SearchResult& s) {
    nlohmann::json probes = nlohmann::json::array();
    for (const auto& p : s.probes) probes.push_back({{"magnitude", p.magnitude}, {"p_detect", p.p_detect}});
    return {{"classname", s.classname},
            {"target", s.spec->row.target},
            {"type", s.spec->row.type},
            {"magnitude_key", s.spec->row.magnitude_key},
            {"within_s", s.spec->row.acceptance.max_ttd_s},
            {"p_detect", s.spec->row.acceptance.p_detect},
            {"resolution", s.spec->resolution},
            {"min_detectable", optional_json(s.min_detectable)},
            {"interval", {s.lower, s.upper}},
            {"probes", probes},
            {"message", s.message}};
}

}  // namespace

nlohmann::json cell_result_json(const CellResult& r) {
    nlohmann::json fa = nlohmann::json::array();
    for (const auto& f : r.false_alarms)
        fa.push_back({{"parameter", f.parameter}, {"t_s", f.t_s}, {"reasons", f.reasons}});
    return {{"error", r.error},
            {"inject_s", r.inject_s},
            {"applied_s", optional_json(r.applied_s)},
            {"detected_s", optional_json(r.detected_s)},
            {"ttd_s", optional_json(r.ttd_s())},
            {"parameter", r.parameter},
            {"reasons", r.reasons},
            {"false_alarms", fa},
            {"end_s", r.end_s},
            {"wall_s", r.wall_s},
            {"samples", r.samples},
            {"model_steps", r.model_steps}};
}

CellResult cell_result_from_json(const nlohmann::json& j) {
    CellResult r;
    r.error = j.value("error", "");
    r.inject_s = j.value("inject_s", 0.0);
    r.applied_s = optional_of(j, "applied_s");
    r.detected_s = optional_of(j, "detected_s");
    r.parameter = j.value("parameter", "");
    r.reasons = j.value("reasons", "");
    for (const auto& f : j.value("false_alarms", nlohmann::json::array()))
        r.false_alarms.push_back({f.value("parameter", ""), f.value("t_s", 0.0), f.value("reasons", "")});
    r.end_s = j.value("end_s", 0.0);
    r.wall_s = j.value("wall_s", 0.0);
    r.samples = j.value("samples", std::uint64_t{0});
    r.model_steps = j.value("model_steps", std::uint64_t{0});
    return r;
}

std::map<std::string, CellResult> read_journal(const std::string& path) {
    std::map<std::string, CellResult> out;
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);) {
        // A line cut short by a kill is not a judged cell.
        const auto j = nlohmann::json::parse(line, nullptr, false);
        if (j.is_discarded() || !j.contains("id") || !j.contains("result")) continue;
        out[j["id"].get<std::string>()] = cell_result_from_json(j["result"]);
    }
    return out;
}

nlohmann::json campaign_json(const CampaignConfig& c, const CampaignResult& r) {
    nlohmann::json cells = nlohmann::json::array(), rows = nlohmann::json::array(),
                   searches = nlohmann::json::array();
    for (const auto& cell : r.cells) {
        auto j = cell_result_json(cell.result);
        j.update({{"id", cell.id},
                  {"suite", cell.suite},
                  {"classname", cell.classname},
                  {"name", cell.name},
                  {"row", cell.row},
                  {"magnitude", cell.magnitude},
                  {"seed", cell.seed},
                  {"verdict", to_string(cell.verdict)},
                  {"message", cell.message}});
        cells.push_back(std::move(j));
    }
    for (const auto& row : r.rows) rows.push_back(row_json(row));
    for (const auto& s : r.searches) searches.push_back(search_json(s));
    return {{"campaign", c.name},
            {"bench", c.bench.bench.name},
            {"seeds", c.seeds},
            {"duration_s", c.duration_s},
            {"interrupted", r.interrupted},
            {"wall_s", r.wall_s},
            {"exit", r.exit_code()},
            {"rows", rows},
            {"cells", cells},
            {"searches", searches}};
}

}  // namespace hilgate::campaign
