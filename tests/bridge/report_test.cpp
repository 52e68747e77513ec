// The report of a hand-made record: error-budget statistics and verdicts computed from residuals whose
// distribution is known by construction, fault outcomes, the HTML's content and size, the JSON summary.
#include <doctest/doctest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "bridge/record/sqlite_db.hpp"
#include "bridge/record/sqlite_recorder.hpp"
#include "bridge/report/html_report.hpp"
#include "bridge/report/svg_plot.hpp"
#include "tests/bridge/record_fixture.hpp"

using namespace hilgate;

namespace {

// Parameter 0: residual +-0.5 sigma alternately (inside the budget, RMS 0.5 sigma).
// Parameter 1: residual +0.5 sigma, except 20 s into a bias fault from 40 s where it is 10 sigma; with `bad`,
// 3 sigma everywhere outside the fault (RMS 3: over budget, though all within the 5-sigma gate).
std::string make_record(const std::string& dir, int samples_per_parameter, bool bad) {
    const auto config = record::test::two_parameter_config(dir);
    const std::string path = dir + "/hand.db";
    auto rec = record::SqliteRecorder::open(path, config);
    const double dt = 100.0 / samples_per_parameter, sigma = 2.0;
    for (int i = 0; i < samples_per_parameter; ++i) {
        const double t = i * dt;
        for (std::size_t p = 0; p < 2; ++p) {
            double z = p == 0 ? (i % 2 ? 0.5 : -0.5) : (bad ? 3.0 : 0.5);
            if (p == 1 && t >= 40 && t < 60) z = 10;
            engine::SampleRecord s{};
            s.parameter = p;
            s.t_capture_s = t;
            s.expected = 1000 + 10 * t;
            s.sigma = sigma;
            s.residual = z * sigma;
            s.measured = s.expected + s.residual;
            rec->on_sample(s);
        }
        // Parameter 1 silent from 50 s to 52.5 s: what went out on the tick, no measurement.
        if (t >= 50 && t < 52.5) {
            engine::SampleRecord s{};
            s.parameter = 1;
            s.t_capture_s = t + 0.05;
            s.measured = s.residual = s.ratio = std::nan("");
            s.expected = 1000 + 10 * t;
            s.sigma = sigma;
            s.silent = true;
            rec->on_sample(s);
        }
    }
    rec->on_health({1, {41.5, validate::Health::ok, validate::Health::failed, validate::kResidual}});
    rec->on_health({1, {63.0, validate::Health::failed, validate::Health::ok, 0}});
    engine::Summary summary;
    summary.faults.push_back(
        {{"baro bias", "baro.altitude_m", "bias", 40.0, 60.0}, "baro_altitude", 41.5, 63.0, "residual"});
    record::RunTotals totals;
    totals.end_s = 100;
    totals.windows = {summary.faults[0].fault};
    totals.counters = {{"bus:adc-429", "words_in", 12345}, {"bus:adc-429", "parity_errors", 7}};
    rec->finish(totals, summary);
    return path;
}

report::RunData load(const std::string& path) {
    record::Database db(path, record::Database::Mode::read_only);
    return report::load_run(db, report::ReportOptions{});
}

}  // namespace

TEST_CASE("report: error budget from residuals of known distribution, fault samples kept out") {
    record::test::TempDir dir;
    const auto run = load(make_record(dir.path, 1000, false));
    REQUIRE(run.parameters.size() == 2);
    const auto& a = run.parameters[0].stats;
    CHECK(a.samples == 1000);
    CHECK(a.counted == 1000);
    CHECK(a.fraction(a.within_1) == 1.0);
    CHECK(a.nrms() == doctest::Approx(0.5));
    CHECK(a.mean_z() == doctest::Approx(0.0));
    CHECK(a.rms_residual() == doctest::Approx(1.0));
    CHECK(a.rms_sigma() == doctest::Approx(2.0));
    CHECK(run.parameters[0].passed);
    // Parameter 1: the fault from 40 s to its recovery at 63 s plus 10 s grace is out: t in [40, 73] at 0.1
    // s.
    const auto& b = run.parameters[1].stats;
    CHECK(b.samples == 1000);  // the 25 values sent while silent are no samples of the budget
    CHECK(b.in_faults == 331);
    CHECK(b.counted == 1000 - 331);
    CHECK(run.parameters[1].sent_while_silent == 25);
    CHECK(run.parameters[0].sent_while_silent == 0);
    CHECK(b.nrms() == doctest::Approx(0.5));
    CHECK(run.parameters[1].passed);
    REQUIRE(run.parameters[1].transitions.size() == 2);
    CHECK(run.parameters[1].transitions[0].to == "FAILED");
}

TEST_CASE("report: a residual three sigma off everywhere fails the budget on RMS, not on the gate") {
    record::test::TempDir dir;
    const auto run = load(make_record(dir.path, 1000, true));
    const auto& p = run.parameters[1];
    CHECK(p.stats.fraction(p.stats.within_k) == 1.0);
    CHECK(p.stats.fraction(p.stats.within_2) == 0.0);
    CHECK(p.stats.nrms() == doctest::Approx(3.0));
    CHECK_FALSE(p.passed);
    CHECK(p.verdict_reason.find("RMS") != std::string::npos);
    const auto verdicts = report::sensor_verdicts(run);
    REQUIRE(verdicts.size() == 2);
    CHECK(verdicts[0].sensor == "adc");
    CHECK(verdicts[0].failed == 0);
    CHECK(verdicts[1].sensor == "baro");
    CHECK(verdicts[1].failed == 1);
}

TEST_CASE("report: the HTML holds the tables and plots, no external reference, and the JSON parses") {
    record::test::TempDir dir;
    const auto run = load(make_record(dir.path, 1000, true));
    const std::string html = report::html_report(run, {});
    CHECK(html.find("<!DOCTYPE html>") == 0);
    CHECK(html.find("pressure_altitude") != std::string::npos);
    CHECK(html.find("baro bias") != std::string::npos);
    CHECK(html.find("DETECTED") != std::string::npos);
    CHECK(html.find(">1.50<") != std::string::npos);   // time to detect: 41.5 - 40
    CHECK(html.find(">12345<") != std::string::npos);  // the bus counter
    std::size_t svgs = 0;
    for (auto at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1)) ++svgs;
    CHECK(svgs == 6);  // value, residual and health per parameter
    CHECK(html.find("class=\"h-failed\"") != std::string::npos);
    CHECK(html.find("src=") == std::string::npos);
    CHECK(html.find("href=") == std::string::npos);
    CHECK(html.find("https:") == std::string::npos);

    const auto j = nlohmann::json::parse(report::json_summary(run, {}).dump());
    CHECK(j["verdict"] == "PASS");
    CHECK(j["error_budget_passed"] == false);
    REQUIRE(j["faults"].size() == 1);
    CHECK(j["faults"][0]["time_to_detect_s"].get<double>() == doctest::Approx(1.5));
    CHECK(j["faults"][0]["recovered_s"].get<double>() == doctest::Approx(63.0));
    CHECK(j["parameters"][1]["passed"] == false);
    CHECK(j["parameters"][1]["rms_residual_over_sigma"].get<double>() == doctest::Approx(3.0));
    CHECK(j["counters"]["bus:adc-429"]["parity_errors"] == 7);
    CHECK(j["sensors"][1]["sensor"] == "baro");
}

TEST_CASE("report: the plots are min/max per pixel column, so the page does not grow with the run") {
    record::test::TempDir small_dir, large_dir;
    const auto small = report::html_report(load(make_record(small_dir.path, 5'000, false)), {});
    const auto large = report::html_report(load(make_record(large_dir.path, 100'000, false)), {});
    CHECK(static_cast<double>(large.size()) < 1.1 * static_cast<double>(small.size()));
    CHECK(large.size() < 400'000);
}

TEST_CASE("report: nice ticks and escaping") {
    CHECK(report::nice_ticks(0, 680, 10) == std::vector<double>{0, 100, 200, 300, 400, 500, 600});
    CHECK(report::nice_ticks(-0.3, 0.3, 4) == std::vector<double>{-0.2, 0, 0.2});
    CHECK(report::escape("a<b & \"c\">") == "a&lt;b &amp; &quot;c&quot;&gt;");
}
