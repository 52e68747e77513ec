#pragma once
// The report of a recorded run: a self-contained HTML page (inline CSS, inline SVG, a few lines of inline
// script, no external URL: it opens offline) and a JSON summary with the same verdicts for machines.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

#include "bridge/report/run_data.hpp"

namespace hilgate::report {

// `appendix`: more sections (the identification of sensors), placed before the configuration.
std::string html_report(const RunData& run, const ReportOptions& options, std::string_view appendix = {});
nlohmann::json json_summary(const RunData& run, const ReportOptions& options);

// Per sensor ("adc"): passed when every parameter it is the reference of passed.
struct SensorVerdict {
    std::string sensor;
    std::size_t parameters = 0;
    std::size_t failed = 0;
};
std::vector<SensorVerdict> sensor_verdicts(const RunData& run);

}  // namespace hilgate::report

namespace hilgate::report {
// The HTML report and its JSON summary beside a record: RUN.db -> RUN.html, RUN.json. Returns the stem.
std::string write_report_beside(const std::string& db_path);
}  // namespace hilgate::report
