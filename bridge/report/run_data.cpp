#include "bridge/report/run_data.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

#include <toml++/toml.h>

#include "bridge/record/sqlite_db.hpp"
#include "bridge/validate/validator.hpp"

namespace hilgate::report {

using record::Database;
using record::Statement;

void BudgetStats::add(double residual, double sigma, double k) {
    const double z = std::abs(residual) / sigma;
    ++counted;
    within_k += z <= k;
    within_1 += z <= 1;
    within_2 += z <= 2;
    within_3 += z <= 3;
    sum_z2 += z * z;
    sum_z += residual / sigma;
    sum_r2 += residual * residual;
    sum_s2 += sigma * sigma;
}

double BudgetStats::nrms() const {
    return counted ? std::sqrt(sum_z2 / static_cast<double>(counted)) : 0;
}
double BudgetStats::mean_z() const {
    return counted ? sum_z / static_cast<double>(counted) : 0;
}
double BudgetStats::rms_residual() const {
    return counted ? std::sqrt(sum_r2 / static_cast<double>(counted)) : 0;
}
double BudgetStats::rms_sigma() const {
    return counted ? std::sqrt(sum_s2 / static_cast<double>(counted)) : 0;
}

std::string RunData::meta_or(const std::string& key, const std::string& fallback) const {
    const auto it = meta.find(key);
    return it == meta.end() ? fallback : it->second;
}

double RunData::time_of(std::size_t bucket) const {
    const std::size_t n =
        parameters.empty() ? 1 : std::max<std::size_t>(1, parameters.front().buckets.size());
    return t0_s + (t1_s - t0_s) * static_cast<double>(bucket) / static_cast<double>(n);
}

namespace {

std::optional<double> opt_real(const Statement& q, int col) {
    if (q.is_null(col)) return std::nullopt;
    return q.real(col);
}

void load_tables(Database& db, RunData& run) {
    for (auto q = db.prepare("SELECT key, value FROM meta"); q.step();) run.meta[q.text(0)] = q.text(1);
    for (auto q = db.prepare("SELECT text FROM config LIMIT 1"); q.step();) run.config_text = q.text(0);
    auto p = db.prepare(
        "SELECT idx, name, model, sensor, unit, circular, source_bus, source_kind, source_label, "
        "gate_sigma FROM parameters ORDER BY idx");
    while (p.step()) {
        ParameterData d;
        d.info = {static_cast<int>(p.integer(0)),
                  p.text(1),
                  p.text(2),
                  p.text(3),
                  p.text(4),
                  p.text(6),
                  p.text(7),
                  p.text(8),
                  p.integer(5) != 0,
                  p.real(9)};
        run.parameters.push_back(std::move(d));
    }
    for (auto q = db.prepare("SELECT name, target, type, start_s, end_s FROM fault_windows"); q.step();)
        run.windows.push_back({q.text(0), q.text(1), q.text(2), "", q.real(3), opt_real(q, 4), {}, {}, ""});
    auto o = db.prepare(
        "SELECT name, target, type, parameter, start_s, end_s, detected_s, recovered_s, reasons "
        "FROM outcomes");
    while (o.step())
        run.outcomes.push_back({o.text(0), o.text(1), o.text(2), o.text(3), o.real(4), opt_real(o, 5),
                                opt_real(o, 6), opt_real(o, 7), o.text(8)});
    for (auto q = db.prepare("SELECT parameter, t_s, reasons FROM false_alarms"); q.step();)
        run.false_alarms.push_back({q.real(1), q.text(0), "", q.text(2)});
    for (auto q = db.prepare("SELECT scope, name, value FROM counters"); q.step();)
        run.counters[q.text(0)][q.text(1)] = q.integer(2);
    auto h = db.prepare("SELECT parameter, t_s, from_health, to_health, reasons FROM health ORDER BY t_s");
    while (h.step()) {
        const auto i = static_cast<std::size_t>(h.integer(0));
        if (i < run.parameters.size())
            run.parameters[i].transitions.push_back({h.real(1), h.text(2), h.text(3), h.text(4)});
    }
}

// Fault intervals per parameter, from the fault's start to its end (or recovery) plus the grace time.
std::vector<std::vector<std::pair<double, double>>> excluded_intervals(const RunData& run, double grace_s) {
    std::vector<std::vector<std::pair<double, double>>> out(run.parameters.size());
    for (std::size_t i = 0; i < run.parameters.size(); ++i) {
        for (const auto& w : run.windows) {
            if (w.target != run.parameters[i].info.model) continue;
            double end = w.end_s.value_or(INFINITY);
            for (const auto& o : run.outcomes)
                if (o.parameter == run.parameters[i].info.name && o.name == w.name && o.recovered_s)
                    end = std::max(end, *o.recovered_s);
            out[i].push_back({w.start_s, end + grace_s});
        }
    }
    return out;
}

void add_to_bucket(Bucket& b, double measured, double expected, double gate, double residual,
                   bool with_reference) {
    const double lo = with_reference ? expected - gate : expected,
                 hi = with_reference ? expected + gate : expected;
    if (b.n++ == 0) {
        b = {1,  measured, measured, expected, expected,
             lo, hi,       residual, residual, with_reference ? gate : 0};
        return;
    }
    b.measured_min = std::min(b.measured_min, measured), b.measured_max = std::max(b.measured_max, measured);
    b.expected_min = std::min(b.expected_min, expected), b.expected_max = std::max(b.expected_max, expected);
    b.band_lo = std::min(b.band_lo, lo), b.band_hi = std::max(b.band_hi, hi);
    b.residual_min = std::min(b.residual_min, residual), b.residual_max = std::max(b.residual_max, residual);
    if (with_reference) b.gate_max = std::max(b.gate_max, gate);
}

void stream_samples(Database& db, RunData& run, const ReportOptions& options) {
    const auto excluded = excluded_intervals(run, options.grace_s);
    const auto buckets = static_cast<std::size_t>(std::max(1, options.buckets));
    for (auto& p : run.parameters) p.buckets.assign(buckets, Bucket{});
    const double span = run.t1_s - run.t0_s;
    auto q = db.prepare(
        std::string(
            "SELECT parameter, t_capture_s, measured, expected, sigma, residual, reasons FROM samples WHERE ") +
        record::measured_samples(db));
    while (q.step()) {
        const auto i = static_cast<std::size_t>(q.integer(0));
        if (i >= run.parameters.size()) continue;
        auto& p = run.parameters[i];
        const double t = q.real(1), sigma = q.real(4), residual = q.real(5);
        const bool with_reference = std::isfinite(sigma) && sigma > 0;
        const double k = p.info.gate_sigma;
        const auto b = std::min(buckets - 1, static_cast<std::size_t>(std::max(
                                                 0.0, (t - run.t0_s) / span * static_cast<double>(buckets))));
        add_to_bucket(p.buckets[b], q.real(2), q.real(3), k * sigma, residual, with_reference);
        ++p.stats.samples;
        const bool in_fault = std::any_of(excluded[i].begin(), excluded[i].end(),
                                          [t](const auto& w) { return t >= w.first && t <= w.second; });
        if (in_fault)
            ++p.stats.in_faults;
        else if (q.integer(6) & validate::kStimulus)
            ++p.stats.paused;
        else if (!with_reference)
            ++p.stats.no_reference;
        else
            p.stats.add(residual, sigma, k);
    }
}

void judge(ParameterData& p, const ReportOptions& o) {
    const auto& s = p.stats;
    if (s.counted == 0) {
        p.verdict_reason = "no samples outside fault windows with a reference";
    } else if (s.fraction(s.within_k) < o.min_within_k) {
        p.verdict_reason = fmt::format("{:.2f} % within {:g} sigma (< {:g} %)", 100 * s.fraction(s.within_k),
                                       p.info.gate_sigma, 100 * o.min_within_k);
    } else if (s.nrms() > o.max_nrms) {
        p.verdict_reason = fmt::format("RMS residual {:.2f} sigma (> {:g})", s.nrms(), o.max_nrms);
    }
    p.passed = p.verdict_reason.empty();
}

// The parameters each stimulus quantity feeds, from the recorded configuration.
std::vector<std::string> feeds_of(const toml::table& config, const std::string& device, const std::string& quantity) {
    std::vector<std::string> out;
    const auto* list = config["stimulus"].as_array();
    if (!list) return out;
    for (const auto& node : *list) {
        const auto* t = node.as_table();
        if (!t || (*t)["name"].value_or(std::string()) != device) continue;
        if (const auto* feeds = (*t)["quantity"][quantity]["feeds"].as_array())
            for (const auto& f : *feeds)
                if (auto name = f.value<std::string>()) out.push_back(*name);
    }
    return out;
}

void load_stimuli(Database& db, RunData& run) {
    if (!db.has_table("stimulus")) return;
    toml::table config;
    try {
        config = toml::parse(run.config_text);
    } catch (const toml::parse_error&) {
    }
    for (auto q = db.prepare("SELECT device, quantity, count(*), sum(settle != 'settled') FROM stimulus WHERE kind = "
                             "'readback' GROUP BY device, quantity ORDER BY device, quantity");
         q.step();) {
        StimulusSeries s{q.text(0), q.text(1), {}, {}, {}, {}, static_cast<std::uint64_t>(q.integer(2)),
                         static_cast<std::uint64_t>(q.integer(3))};
        s.feeds = feeds_of(config, s.device, s.quantity);
        run.stimuli.push_back(std::move(s));
    }
    for (auto& s : run.stimuli) {
        const std::uint64_t every = std::max<std::uint64_t>(1, s.readbacks / 2000);
        auto q = db.prepare("SELECT t_s, commanded, actual FROM stimulus WHERE kind = 'readback' AND device = ? AND "
                            "quantity = ? ORDER BY rowid");
        q.bind(1, std::string_view(s.device)).bind(2, std::string_view(s.quantity));
        for (std::uint64_t i = 0; q.step(); ++i) {
            if (i % every) continue;
            s.t_s.push_back(q.real(0));
            s.commanded.push_back(q.real(1));
            s.actual.push_back(q.real(2));
        }
    }
}

}  // namespace

RunData load_run(Database& db, const ReportOptions& options) {
    for (const char* table : {"meta", "parameters", "samples", "health", "counters"})
        if (!db.has_table(table))
            throw record::RecordError(db.path() + ": not a hilgate record (no table " + table + ")");
    RunData run;
    load_tables(db, run);
    auto range = db.prepare("SELECT min(t_capture_s), max(t_capture_s) FROM samples");
    range.step();
    run.t0_s = std::min(0.0, range.is_null(0) ? 0.0 : range.real(0));
    run.t1_s = std::max(
        {range.is_null(1) ? 0.0 : range.real(1), std::stod(run.meta_or("end_s", "0")), run.t0_s + 1});
    stream_samples(db, run, options);
    load_stimuli(db, run);
    if (db.has_column("samples", "silent"))
        for (auto q =
                 db.prepare("SELECT parameter, count(*) FROM samples WHERE silent = 1 GROUP BY parameter");
             q.step();)
            if (const auto i = static_cast<std::size_t>(q.integer(0)); i < run.parameters.size())
                run.parameters[i].sent_while_silent = static_cast<std::uint64_t>(q.integer(1));
    for (auto& p : run.parameters) judge(p, options);
    return run;
}

}  // namespace hilgate::report
