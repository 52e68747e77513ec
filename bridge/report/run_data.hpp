#pragma once
// A recorded run (RUN.db) loaded for the report: the parameter table, each parameter's series downsampled to
// min/max per time bucket (one bucket per plot pixel column), its error-budget statistics, health
// transitions, the fault campaign with its outcomes, and the counters. Memory is O(parameters x buckets),
// whatever the run length: samples are streamed once.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hilgate::record {
class Database;
}

namespace hilgate::report {

struct ReportOptions {
    int buckets = 600;           // time buckets per plot (min/max each)
    double min_within_k = 0.99;  // pass: at least this fraction of samples within k sigma ...
    double max_nrms = 1.5;  // ... and RMS(residual / sigma) at most this (1 when the model's sigma is right)
    double grace_s = 10;    // after a fault ends (or recovers) its samples stay out of the budget this long
};

struct Bucket {
    std::uint32_t n = 0;
    double measured_min = 0, measured_max = 0;
    double expected_min = 0, expected_max = 0;
    double band_lo = 0, band_hi = 0;  // expected -/+ k sigma, envelope
    double residual_min = 0, residual_max = 0;
    double gate_max = 0;  // k sigma, envelope (the residual band)
};

// Residuals against the model's error budget, over the samples no fault explains.
struct BudgetStats {
    std::uint64_t samples = 0;  // all samples of the parameter
    std::uint64_t counted = 0;  // in the budget (with a reference, outside fault windows)
    std::uint64_t in_faults = 0;
    std::uint64_t no_reference = 0;
    std::uint64_t paused = 0;  // not judged: the stimulus feeding it was not settled (reasons & stimulus)
    std::uint64_t within_k = 0, within_1 = 0, within_2 = 0, within_3 = 0;
    double sum_z2 = 0, sum_z = 0, sum_r2 = 0, sum_s2 = 0;
    void add(double residual, double sigma, double k);
    double fraction(std::uint64_t n) const {
        return counted ? static_cast<double>(n) / static_cast<double>(counted) : 0;
    }
    double nrms() const;    // RMS of residual / sigma
    double mean_z() const;  // mean of residual / sigma (a bias in sigmas)
    double rms_residual() const;
    double rms_sigma() const;
};

struct ParameterInfo {
    int idx = 0;
    std::string name, model, sensor, unit, source_bus, source_kind, source_label;
    bool circular = false;
    double gate_sigma = 5;
};

struct Transition {
    double t_s;
    std::string from, to, reasons;
};

struct ParameterData {
    ParameterInfo info;
    std::vector<Bucket> buckets;
    BudgetStats stats;
    std::uint64_t sent_while_silent = 0;  // values sent on the tick with no measurement (samples.silent)
    std::vector<Transition> transitions;
    bool passed = false;
    std::string verdict_reason;  // why it failed, "" when it passed
};

struct FaultRow {
    std::string name, target, type, parameter;
    double start_s = 0;
    std::optional<double> end_s, detected_s, recovered_s;
    std::string reasons;
};

// One [[stimulus]] quantity over the run (readbacks, decimated to about 2000 points): what hilgate commanded,
// what the device measured it applied (SI), and the parameters it feeds (their measured values are plotted
// with it).
struct StimulusSeries {
    std::string device, quantity;
    std::vector<double> t_s, commanded, actual;
    std::vector<std::string> feeds;
    std::uint64_t readbacks = 0, not_settled = 0;
};

struct RunData {
    std::map<std::string, std::string> meta;
    std::string config_text;
    double t0_s = 0, t1_s = 1;  // the plots' time axis
    std::vector<ParameterData> parameters;
    std::vector<StimulusSeries> stimuli;
    std::vector<FaultRow> windows;         // the campaign (outcome fields empty)
    std::vector<FaultRow> outcomes;        // per fault and parameter
    std::vector<Transition> false_alarms;  // `from` holds the parameter name
    std::map<std::string, std::map<std::string, std::int64_t>> counters;  // scope -> name -> value
    std::string meta_or(const std::string& key, const std::string& fallback) const;
    double time_of(std::size_t bucket) const;  // bucket start
};

// Throws record::RecordError when the file is not a hilgate record.
RunData load_run(record::Database& db, const ReportOptions& options);

}  // namespace hilgate::report
