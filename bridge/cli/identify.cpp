// `hilgate identify INPUT --sensor NAME`: what a unit is (dynamics, errors, Allan deviation), graded against
// its configured model and the seed's ranges, with a model file and an HTML report on request.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>

#include "bridge/cli/command.hpp"
#include "bridge/identify/identify_report.hpp"
#include "bridge/identify/input.hpp"

namespace hilgate::cli {

std::string identify_manual();

namespace {

struct IdentifyOptions {
    identify::InputOptions input;
    bool json = false;
    std::string model_out, report;
};

std::string text_line(const identify::Quantity& q) {
    return fmt::format("    {:<16} {:>12.6g}  95 % [{:.6g}, {:.6g}]{}\n", q.name, q.estimate.value,
                       q.estimate.ci_low, q.estimate.ci_high, q.key.empty() ? "" : "  (" + q.key + ")");
}

void print_text(const identify::OutputReport& r) {
    std::cout << fmt::format("{}.{}  {} samples every {:g} s\n", r.spec.sensor, r.spec.output, r.samples,
                             r.ts);
    if (r.dynamics.identifiable)
        std::cout << fmt::format("  dynamics: order {}, fit {:.1f} %, delay {:g} s\n", r.dynamics.order,
                                 r.dynamics.fit_percent, r.dynamics.delay_s.value);
    for (const auto& q : identify::quantities(r)) std::cout << text_line(q);
    for (const auto& g : r.grades)
        std::cout << fmt::format("  {:<8} {} = {:.6g} against the {} ({}), margin {:.3g}\n",
                                 to_string(g.verdict), g.parameter, g.value, g.against,
                                 g.expected ? fmt::format("{:.6g}", *g.expected)
                                            : fmt::format("{:g}..{:g}", *g.range_lo, *g.range_hi),
                                 g.margin);
    for (const auto& w : r.warnings) std::cout << "  warning: " << w << "\n";
}

void write_file(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out) throw UsageError("cannot write '" + path + "'");
}

int run_identification(const IdentifyOptions& o) {
    identify::LoadedInput in;
    std::vector<identify::OutputReport> reports;
    try {
        in = identify::load_input(o.input);
        for (const auto& ch : in.channels) reports.push_back(identify::identify_output(ch.spec, ch.series));
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    if (o.json) {
        nlohmann::json j{{"input", o.input.path},
                         {"sensor", o.input.sensor},
                         {"outputs", nlohmann::json::array()},
                         {"warnings", in.warnings}};
        for (const auto& r : reports) j["outputs"].push_back(identify::to_json(r));
        std::cout << j.dump(2) << "\n";
    } else {
        for (const auto& w : in.warnings) std::cout << "warning: " << w << "\n";
        for (const auto& r : reports) print_text(r);
    }
    if (!o.model_out.empty()) {
        if (in.type.empty()) throw UsageError("--out needs the sensor type: give --config or --type");
        write_file(o.model_out, identify::model_toml(o.input.sensor, in.type, in.given, reports));
    }
    if (!o.report.empty()) write_file(o.report, identify::html_report(o.input.path, reports));
    for (const auto& r : reports)
        for (const auto& g : r.grades)
            if (g.verdict == identify::Verdict::fail) return 1;
    return 0;
}

}  // namespace

int run_identify(int argc, char** argv) {
    CLI::App app("hilgate identify");
    IdentifyOptions o;
    auto& i = o.input;
    app.add_option("INPUT", i.path, "simulate CSV, plain CSV t_s,value[,truth], or a record RUN.db")
        ->required();
    app.add_option("--sensor", i.sensor, "the sensor (simulate's <sensor>. prefix; a name for a plain CSV)")
        ->required();
    app.add_option("--output", i.output, "one output of the sensor (default: all)");
    app.add_flag("--json", o.json, "the JSON contract on stdout instead of text");
    app.add_option("--out", o.model_out, "write a [[sensor]] block with the identified parameters");
    app.add_option("--report", o.report, "write an HTML report");
    app.add_flag("--raw", i.raw, "Allan deviation of the raw output instead of the error");
    app.add_option("--column", i.column, "the measured column (plain CSV: default 'value')");
    app.add_option("--truth-column", i.truth_column, "the truth column");
    app.add_option("--config", i.config, "the bench configuration: the sensor's type and configured values");
    app.add_option("--type", i.type, "the sensor type when there is no configuration (seed grading)");
    app.add_option("--order", i.order, "1 first-order lag, 2 second order (default: the type's, else chosen)")
        ->check(CLI::Range(0, 2));
    if (!parse(app, argc, argv, identify_manual())) return 0;
    return run_identification(o);
}

std::string identify_manual() {
    return R"(NAME
  hilgate identify - what a sensor is: dynamics, errors, Allan deviation, graded against its model and the seed

SYNOPSIS
  hilgate identify INPUT --sensor NAME [--output OUT] [--json] [--out MODEL.toml] [--report FILE.html] [--raw]
                   [--column C --truth-column T] [--config CONFIG | --type TYPE] [--order 1|2]

DESCRIPTION
  INPUT is a `hilgate simulate` CSV (truth.* and <sensor>.<output> columns), a plain CSV t_s,value[,truth]
  (--column, --truth-column), or a record RUN.db (its measured samples, resampled to an even grid; the truth
  is rebuilt from the configuration the record keeps, and in a closed-loop record the stimulus devices'
  recorded readbacks, interpolated, replace what they were commanded). Each output is identified against its truth:
  - dynamics: an ARX model (first-order lag T, or second order omega and zeta, and a pure delay) by least
    squares refined with instrumental variables, z-poles mapped to s, with 95 % intervals (delta method,
    inflated for coloured residuals) and the fit (100 (1 - |y - model| / |y - mean|)). Where the truth steps
    cleanly, the step's overshoot and peak time (or 63 % rise) cross-check the fit. When the truth does not
    excite the link: "not identifiable: the truth has no excitation at these frequencies".
  - errors: bias and scale factor (regression of output - link(truth) on the truth), the fast fluctuation's
    sigma (robust, above 5 link time constants), a first-order Gauss-Markov sigma and tau (AR(1) of block
    means), a random walk (Allan slope +1/2); sigma against the truth in 8 bins: sigma_H0 + aH + bH^2 (H km)
    for baro_altimeter, constant + percent of range for radio_altimeter, doppler and inter_aircraft ranges.
  - Allan deviation of the error (of the raw output with --raw): overlapping estimator, octave tau grid,
    a chi-squared 95 % interval with edf = N/m - 1, the terms read off fitted slopes (N at 1 s, K at 3 s,
    B = flat minimum / 0.664, Q, rate ramp), in unit/sqrt(Hz) and unit*sqrt(h); a warning when the long-tau
    end has fewer than 8 clusters.
  - grades: each parameter against the configured value (--config, or the record's; PASS within
    max(1.96 SE, floor x value): floor 3 % dynamics, 15 % GM sigma, 25 % GM tau, 10 % else; MARGINAL within
    twice that) and against the seed's ranges (PASS inside, MARGINAL outside by <= 1.96 SE, FAIL beyond).

OPTIONS
  --sensor NAME      the sensor (required)
  --output OUT       one output (default: every output of the sensor)
  --json             print the JSON contract (below)
  --out MODEL.toml   a [[sensor]] block: the configured keys with the identified values in their place
  --report FILE      an HTML report: Allan plot, step response, autocorrelation, grades
  --raw              Allan deviation of the raw output
  --column C         the measured column;  --truth-column T  the truth column
  --config CONFIG    the bench's configuration (type and configured parameters of NAME)
  --type TYPE        the sensor type without a configuration (seed grading, --out)
  --order 1|2        the link's order (default: the type's, else the better of the two)

JSON CONTRACT (--json)
  {"input", "sensor", "warnings": [..], "outputs": [ one object per output:
    {"sensor", "output", "type" (or null), "unit", "samples", "sample_interval_s",
     "dynamics": {"order", "identifiable", "reason" (null when identifiable), "time_constant_s",
                  "omega_radps", "zeta", "delay_s" (each an estimate or null), "fit_percent",
                  "residual_sigma", "step_check": null | {"t_step_s", "amplitude", "overshoot",
                  "peak_time_s", "zeta", "omega_radps", "time_constant_s"}},
     "errors": {"bias", "scale_factor", "white_sigma" (estimates), "mean_error",
                "gauss_markov": null | {"sigma", "tau_s"}, "random_walk": null | term,
                "sigma_vs_truth": null | {"x_scale", "centre": [..], "sigma": [..], "count": [..],
                                          "coefficients": [c0, c1(, c2)] (estimates)}},
     "allan": {"input": "error" | "raw", "tau_s": [..], "adev": [..], "ci_low": [..], "ci_high": [..],
               "n": [..] (terms in the overlapping sum),
               "terms": {"quantisation", "white", "bias_instability", "random_walk", "rate_ramp"}},
     "grade": [{"parameter" (the bench key, else the quantity), "quantity", "value", "expected" (or null),
                "range": [lo, hi] (or null), "verdict": "PASS" | "MARGINAL" | "FAIL", "margin" (> 0 inside,
                units of the value), "against": "model" | "seed", "source"}],
     "warnings": [..]}]}
  An estimate is {"value", "std_error", "ci_low", "ci_high"} (95 %). A term is {"value", "unit",
  "read_tau_s", "read_adev", "fit_from_s", "fit_to_s"} (+ "per_sqrt_h": {"value", "unit"} for white and
  random_walk). A quantity that was not found is null: the JSON never holds NaN.

EXAMPLES
  hilgate simulate examples/sim-air-data.toml --duration 600 --rate 100 --out air.csv
  hilgate identify air.csv --sensor adc --output pressure_altitude_m --config examples/sim-air-data.toml
  hilgate identify baro.csv --sensor baro --config bench.toml --json --out baro-identified.toml --report baro.html
  hilgate identify unit.csv --sensor unit --truth-column reference --order 1

EXIT STATUS
  0 identified, no FAIL grade; 1 a grade is FAIL; 2 bad input: no truth (a closed-loop record without its
  stimulus readbacks, a CSV without a truth column), a constant signal, a NaN or non-numeric cell, fewer than 200 samples,
  uneven rows
)";
}

}  // namespace hilgate::cli
