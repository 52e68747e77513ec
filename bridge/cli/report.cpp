// `hilgate report RUN.db --out report.html`: the HTML report and its JSON summary of a recorded run.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "bridge/cli/command.hpp"
#include "bridge/identify/identify.hpp"
#include "bridge/identify/identify_report.hpp"
#include "bridge/identify/input.hpp"
#include "bridge/record/sqlite_db.hpp"
#include "bridge/report/html_report.hpp"

namespace hilgate::cli {

std::string report_manual();

namespace {

void write_file(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out.flush()) throw UsageError(path + ": cannot write");
}

std::string json_path_for(const std::string& html) {
    std::filesystem::path p(html);
    return (p.parent_path() / (p.stem().string() + ".json")).string();
}

// `--identify SENSOR`: each output of the sensor identified against the record's truth, as `hilgate identify`
// RUN.db --sensor SENSOR does it: the HTML sections (with their style) and the JSON objects.
struct Identification {
    std::string html;
    nlohmann::json json = nlohmann::json::array();
};

Identification identify_sensors(const std::string& db_path, const std::vector<std::string>& sensors) {
    Identification out;
    if (sensors.empty()) return out;
    out.html = "<h2>Identification</h2>\n<style>" + std::string(identify::section_style()) + "</style>\n";
    for (const auto& sensor : sensors) {
        try {
            identify::InputOptions options;
            options.path = db_path;
            options.sensor = sensor;
            const auto in = identify::load_input(options);
            for (const auto& ch : in.channels) {
                const auto r = identify::identify_output(ch.spec, ch.series);
                out.html += identify::html_section(r);
                out.json.push_back(identify::to_json(r));
            }
        } catch (const std::invalid_argument& e) {
            throw UsageError("--identify " + sensor + ": " + e.what());
        }
    }
    return out;
}

}  // namespace

int run_report(int argc, char** argv) {
    CLI::App app{"report on a recorded run", "hilgate report"};
    std::string db_path, out = "report.html", json;
    report::ReportOptions options;
    app.add_option("RUN.db", db_path, "the record of a run")->required();
    app.add_option("--out,-o", out, "the HTML file (default report.html)");
    app.add_option("--json", json, "the JSON summary (default: beside the HTML, same stem, .json)");
    app.add_option("--min-within", options.min_within_k,
                   "pass: fraction of samples within k sigma (default 0.99)")
        ->check(CLI::Range(0.0, 1.0));
    app.add_option("--max-nrms", options.max_nrms, "pass: largest RMS(residual/sigma) (default 1.5)")
        ->check(CLI::PositiveNumber);
    app.add_option("--buckets", options.buckets, "time buckets (pixel columns) per plot (default 600)")
        ->check(CLI::Range(10, 4000));
    std::vector<std::string> identify_sensors_of;
    app.add_option("--identify", identify_sensors_of, "add the identification of this sensor (repeatable)");
    if (!parse(app, argc, argv, report_manual())) return 0;
    if (!std::filesystem::is_regular_file(db_path)) throw UsageError(db_path + ": no such record");
    if (json.empty()) json = json_path_for(out);
    record::Database db(db_path, record::Database::Mode::read_only);
    const auto run = report::load_run(db, options);
    const auto identification = identify_sensors(db_path, identify_sensors_of);
    write_file(out, report::html_report(run, options, identification.html));
    auto summary = report::json_summary(run, options);
    if (!identify_sensors_of.empty()) summary["identify"] = identification.json;
    write_file(json, summary.dump(2) + "\n");
    std::cout << out << ": campaign " << summary["verdict"].get<std::string>() << ", error budget "
              << (summary["error_budget_passed"].get<bool>() ? "PASS" : "FAIL") << " ("
              << run.parameters.size() << " parameters); summary in " << json << '\n';
    return 0;
}

std::string report_manual() {
    return R"(hilgate report - the HTML report and JSON summary of a recorded run

SYNOPSIS
  hilgate report RUN.db [--out report.html] [--json FILE] [--min-within F] [--max-nrms X] [--buckets N]
                 [--identify SENSOR]...

DESCRIPTION
  Reads RUN.db and writes one self-contained HTML file (inline SVG and CSS, no external URL: it opens
  offline) with the campaign verdict; every injected fault against its detection (time to detect,
  recovery) and the false alarms; a pass/fail table per sensor against the model's error budget; the bus,
  engine and recorder counters; and per parameter: measured vs reference with the +-k sigma band, the
  residual against its gate, and the health timeline, with fault windows shaded and detections marked.
  Long series are reduced to min/max per pixel column, so the file size does not grow with the run.
  A JSON summary with the same figures is written beside it (report.json for report.html).
  With --identify SENSOR, each output of that sensor is identified against the record's truth as
  `hilgate identify RUN.db --sensor SENSOR` does it (dynamics, error model, Allan deviation, grades); the
  report gains its section and the JSON an "identify" list of the same objects as `identify --json`.

  Error budget: over the samples that no fault window explains (a fault's window up to its recovery, plus
  10 s), a parameter passes when at least F of them are within k sigma of the reference (k = its
  gate_sigma) and RMS(residual/sigma) <= X; a sensor passes when all its parameters do.

OPTIONS
  --out, -o FILE     the HTML report (default report.html)
  --json FILE        the JSON summary (default: FILE with .json)
  --min-within F     fraction within k sigma to pass, 0..1 (default 0.99)
  --max-nrms X       largest RMS residual in sigmas to pass (default 1.5)
  --buckets N        pixel columns per plot (default 600)
  --identify SENSOR  add the identification of a sensor (repeat for more)

EXAMPLES
  hilgate report runs/demo.db --out /tmp/demo.html && chromium /tmp/demo.html

EXIT STATUS
  0 written (whatever the verdicts: they are in the report); 2 bad options, or RUN.db is missing or not a
  hilgate record.
)";
}

}  // namespace hilgate::cli
