#include "bridge/campaign/campaign_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <semaphore>
#include <thread>

#include "bridge/campaign/sut_judge.hpp"

namespace hilgate::campaign {

namespace {

struct Job {
    RowSpec row;  // with the magnitude of this cell
    CellRecord record;
    double duration_s = 0;
};

// Judges cells; run() may be called from several threads at once (the matrix and each search), and at most
// control.jobs cells are judged at any time (one with a SUT: it judges live, on its one set of buses).
class Executor {
  public:
    Executor(const CampaignConfig& c, const RunControl& control, std::size_t total)
        : c_(c), control_(control), total_(total), slots_(c.sut ? 1 : std::clamp(control.jobs, 1u, kMaxJobs)) {}

    bool stopped() const { return interrupted_ || (control_.stop && control_.stop->load()); }

    // Judges every job, each in a free slot; a job left when the stop flag is set is skipped.
    void run(std::vector<Job>& jobs) {
        std::atomic<std::size_t> next{0};
        const auto work = [&] {
            for (std::size_t i; (i = next++) < jobs.size();) {
                slots_.acquire();
                judge(jobs[i]);
                slots_.release();
            }
        };
        const unsigned n =
            c_.sut ? 1u : std::clamp(static_cast<unsigned>(jobs.size()), 1u, std::clamp(control_.jobs, 1u, kMaxJobs));
        std::vector<std::thread> threads;
        for (unsigned t = 1; t < n; ++t) threads.emplace_back(work);
        work();
        for (auto& t : threads) t.join();
    }

  private:
    void judge(Job& job) {
        CellRecord& r = job.record;
        if (job.row.start_s >= c_.duration_s) {
            r.verdict = Verdict::skipped;
            r.message = "starts at " + number_text(job.row.start_s) + " s, after the run ends at " +
                        number_text(c_.duration_s) + " s";
        } else if (auto it = control_.resumed.find(r.id); it != control_.resumed.end()) {
            r.result = it->second;
        } else if (stopped()) {
            r.verdict = Verdict::skipped;
            r.message = "interrupted before it ran";
            return;
        } else {
            r.result = c_.sut ? judge_sut_cell(c_, job.row, r.magnitude, r.seed, job.duration_s)
                              : judge_cell(c_, job.row, r.magnitude, r.seed, job.duration_s);
            if (r.result.interrupted) {  // the live engine took the Ctrl-C: this cell and the rest are not run
                interrupted_ = true;
                r.verdict = Verdict::skipped;
                r.message = "interrupted while it ran";
                return;
            }
            const std::lock_guard lock(mutex_);
            if (control_.on_cell) control_.on_cell(r);
        }
        const std::lock_guard lock(mutex_);
        ++done_;
        if (control_.on_progress) control_.on_progress(done_, total_);
    }

    const CampaignConfig& c_;
    const RunControl& control_;
    std::size_t total_, done_ = 0;
    std::mutex mutex_;
    std::atomic<bool> interrupted_{false};
    static constexpr unsigned kMaxJobs = 1024;
    std::counting_semaphore<kMaxJobs> slots_;
};

Job make_job(const CampaignConfig& c, const RowSpec& row, double magnitude, std::uint64_t seed,
             std::string prefix) {
    Job j{row, {}, c.duration_s};
    j.row.magnitude = magnitude;
    CellRecord& r = j.record;
    r.suite = suite_of(c.bench, row.target);
    r.classname = r.suite + "." + row.type;
    const auto m = magnitude_label(row, magnitude);
    r.name =
        (m.empty() ? "" : m + " ") + "start=" + number_text(row.start_s) + " seed=" + std::to_string(seed);
    r.id = prefix + r.classname + "/" + r.name;
    r.magnitude = magnitude;
    r.seed = seed;
    return j;
}

std::string false_alarm_text(const std::vector<engine::FalseAlarm>& fa, int allowed) {
    std::string out = std::to_string(fa.size()) + " false alarm" + (fa.size() == 1 ? "" : "s") +
                      " (allowed " + std::to_string(allowed) + "):";
    for (std::size_t i = 0; i < fa.size() && i < 3; ++i)
        out += " " + fa[i].parameter + " at " + number_text(std::round(fa[i].t_s * 100) / 100) + " s (" +
               fa[i].reasons + ")";
    return out;
}

// A cell against its acceptance; a miss fails the cell only when its row misses its detection probability.
void judge_cell_verdict(CellRecord& r, const Acceptance& a, bool row_meets_p_detect, bool sut) {
    if (r.verdict == Verdict::skipped) return;
    const CellResult& c = r.result;
    if (!c.error.empty()) {
        r.verdict = Verdict::error, r.message = c.error;
    } else if (!c.detected_s && !c.applied_s) {
        r.verdict = Verdict::error,
        r.message = "the fault never changed what the bus delivered (a rig problem)";
    } else if (static_cast<int>(c.false_alarms.size()) > a.false_alarms) {
        r.verdict = Verdict::failure, r.message = false_alarm_text(c.false_alarms, a.false_alarms);
    } else if (!c.detected_within(a.max_ttd_s) && !row_meets_p_detect) {
        r.verdict = Verdict::failure;
        const std::string allowed = "allowed " + number_text(a.max_ttd_s) + " s";
        r.message = c.detected_s ? std::string(sut ? "late: the SUT reacted " : "late: detected ") +
                                       number_text(std::round(*c.ttd_s() * 100) / 100) +
                                       " s after the injection, " + allowed
                                 : std::string(sut ? "missed: the SUT did not react (" : "missed: not detected (") +
                                       allowed + ")";
    }
}

RowResult aggregate(const RowSpec& spec, std::vector<CellRecord*> cells, bool sut) {
    RowResult row;
    row.spec = &spec;
    row.cells = cells.size();
    for (const CellRecord* c : cells) {
        if (c->verdict == Verdict::skipped) continue;
        if (!c->result.error.empty()) {
            ++row.errors;
            continue;
        }
        ++row.run;
        if (c->result.detected_within(spec.acceptance.max_ttd_s)) ++row.detected;
        if (c->result.ttd_s()) row.ttd_s.push_back(*c->result.ttd_s());
        row.with_false_alarms += !c->result.false_alarms.empty();
    }
    std::sort(row.ttd_s.begin(), row.ttd_s.end());
    row.p_detect = row.run ? static_cast<double>(row.detected) / static_cast<double>(row.run) : 0;
    row.p_false_alarm =
        row.run ? static_cast<double>(row.with_false_alarms) / static_cast<double>(row.run) : 0;
    const bool meets = row.run > 0 && row.p_detect + 1e-9 >= spec.acceptance.p_detect;
    for (CellRecord* c : cells) judge_cell_verdict(*c, spec.acceptance, meets, sut);
    row.passed = meets && row.run == row.cells;
    for (const CellRecord* c : cells) row.passed &= c->verdict == Verdict::pass;
    char text[160];
    std::snprintf(text, sizeof text, "P_D %.2f (required %.2f) over %zu of %zu cells", row.p_detect,
                  spec.acceptance.p_detect, row.run, row.cells);
    row.message = text;
    return row;
}

double probe(const CampaignConfig& c, const SearchSpec& s, double m, Executor& ex, SearchResult& out) {
    std::vector<Job> jobs;
    for (auto seed : c.seeds) {
        jobs.push_back(make_job(c, s.row, m, seed, "search:"));
        // Detection within within_s is all a probe asks: it ends a tick after that.
        jobs.back().duration_s = std::min(c.duration_s, s.row.start_s + s.row.acceptance.max_ttd_s + 0.1);
    }
    ex.run(jobs);
    std::size_t run = 0, detected = 0;
    for (const auto& j : jobs) {
        if (j.record.verdict == Verdict::skipped || !j.record.result.error.empty()) continue;
        ++run;
        detected += j.record.result.detected_within(s.row.acceptance.max_ttd_s);
    }
    const double p = run ? static_cast<double>(detected) / static_cast<double>(run) : 0;
    out.probes.push_back({m, p});
    return p;
}

// Bisection on the magnitude, assuming detection grows with it: undetected at lower, detected at upper.
SearchResult search(const CampaignConfig& c, const SearchSpec& s, Executor& ex) {
    SearchResult r;
    r.spec = &s;
    r.suite = suite_of(c.bench, s.row.target);
    r.classname = r.suite + "." + s.row.type;
    const double need = s.row.acceptance.p_detect - 1e-9;
    r.lower = s.from, r.upper = s.to;
    if (probe(c, s, s.to, ex, r) < need) {
        r.message = "not detected within " + number_text(s.row.acceptance.max_ttd_s) + " s even at " +
                    number_text(s.to);
        return r;
    }
    if (probe(c, s, s.from, ex, r) >= need) {
        r.min_detectable = s.from, r.upper = s.from;
        r.message = "detected already at the lower bound " + number_text(s.from);
        return r;
    }
    while (r.upper - r.lower > s.resolution && !ex.stopped()) {
        const double mid = 0.5 * (r.lower + r.upper);
        (probe(c, s, mid, ex, r) >= need ? r.upper : r.lower) = mid;
    }
    if (ex.stopped()) {
        r.message = "interrupted";
        return r;
    }
    r.min_detectable = r.upper;
    r.message = "detected at P_D >= " + number_text(s.row.acceptance.p_detect) + " within " +
                number_text(s.row.acceptance.max_ttd_s) + " s from " + number_text(r.upper);
    return r;
}

std::size_t planned_cells(const CampaignConfig& c) {
    std::size_t n = c.rows.size() * c.seeds.size();
    for (const auto& s : c.searches)
        n += c.seeds.size() *
             (2 + static_cast<std::size_t>(std::ceil(std::log2((s.to - s.from) / s.resolution))));
    return n;
}

}  // namespace

std::string_view to_string(Verdict v) {
    switch (v) {
        case Verdict::pass:
            return "pass";
        case Verdict::failure:
            return "failure";
        case Verdict::error:
            return "error";
        case Verdict::skipped:
            return "skipped";
    }
    return "?";
}

std::optional<double> RowResult::median_ttd_s() const {
    if (ttd_s.empty()) return std::nullopt;
    const std::size_t n = ttd_s.size();
    return n % 2 ? ttd_s[n / 2] : 0.5 * (ttd_s[n / 2 - 1] + ttd_s[n / 2]);
}

std::optional<double> RowResult::max_ttd_s() const {
    if (ttd_s.empty()) return std::nullopt;
    return ttd_s.back();
}

int CampaignResult::exit_code() const {
    if (interrupted) return 1;
    for (const auto& r : rows)
        if (!r.passed) return 1;
    for (const auto& s : searches)
        if (!s.min_detectable) return 1;
    return 0;
}

std::string suite_of(const config::BridgeConfig& bench, const std::string& target) {
    for (const auto& p : bench.parameters)
        if (p.model == target) return p.name;
    return target;
}

CampaignResult run_campaign(const CampaignConfig& c, const RunControl& control) {
    const auto t0 = std::chrono::steady_clock::now();
    CampaignResult out;
    Executor ex(c, control, planned_cells(c));
    std::vector<Job> jobs;
    for (const auto& row : c.rows)
        for (auto seed : c.seeds) jobs.push_back(make_job(c, row, row.magnitude, seed, ""));
    // The searches bisect beside the matrix, so their sequential probes fill the slots the matrix leaves (a
    // SUT's cells run on this thread: it is the one that takes Ctrl-C while a live engine runs).
    std::vector<SearchResult> found(c.searches.size());
    std::vector<std::thread> searchers;
    if (!c.sut)
        for (std::size_t i = 0; i < c.searches.size(); ++i)
            searchers.emplace_back([&, i] { found[i] = search(c, c.searches[i], ex); });
    ex.run(jobs);
    for (auto& t : searchers) t.join();
    if (c.sut)
        for (std::size_t i = 0; i < c.searches.size(); ++i) found[i] = search(c, c.searches[i], ex);
    for (std::size_t i = 0; i < jobs.size(); ++i) jobs[i].record.row = i / c.seeds.size();
    for (auto& j : jobs) out.cells.push_back(std::move(j.record));
    for (std::size_t r = 0; r < c.rows.size(); ++r) {
        std::vector<CellRecord*> cells;
        for (auto& cell : out.cells)
            if (cell.row == r) cells.push_back(&cell);
        RowResult row = aggregate(c.rows[r], cells, c.sut.has_value());
        row.suite = cells.front()->suite;
        row.classname = cells.front()->classname;
        const auto m = magnitude_label(c.rows[r], c.rows[r].magnitude);
        row.label = (m.empty() ? "" : m + " ") + "start=" + number_text(c.rows[r].start_s);
        out.rows.push_back(std::move(row));
    }
    out.searches = std::move(found);
    out.interrupted = ex.stopped();
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace hilgate::campaign
