// `hilgate campaign CAMPAIGN.toml [--out DIR] [--junit FILE.xml] [-j N] [--resume]`: a fault matrix judged
// in-process by hilgate's own validation, or live by the system under test ([sut]), with JUnit, JSON, SQLite
// and an HTML coverage matrix.
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "bridge/campaign/campaign_outputs.hpp"
#include "bridge/cli/command.hpp"

namespace hilgate::cli {

std::string campaign_manual();

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_interrupt(int) {
    g_stop.store(true);
}

struct CampaignArgs {
    std::string file, out, junit;
    unsigned jobs = 0;
    bool resume = false, no_progress = false;
};

std::string clock_text(double s) {
    char text[32];
    const auto t = static_cast<long>(s + 0.5);
    std::snprintf(text, sizeof text, "%ld:%02ld", t / 60, t % 60);
    return text;
}

// A one-line bar with the ETA from the cells done so far (resumed cells count as instant).
class Progress {
  public:
    explicit Progress(bool on) : on_(on), t0_(std::chrono::steady_clock::now()) {}
    void operator()(std::size_t done, std::size_t total) {
        if (!on_) return;
        total = std::max(total, done);
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
        const double eta = done ? elapsed / static_cast<double>(done) * static_cast<double>(total - done) : 0;
        constexpr int kWidth = 30;
        const int filled = static_cast<int>(kWidth * done / std::max<std::size_t>(total, 1));
        std::fprintf(stderr, "\r[%s%s] %zu/%zu cells  %s elapsed  ETA %s ", std::string(filled, '#').c_str(),
                     std::string(kWidth - filled, '.').c_str(), done, total, clock_text(elapsed).c_str(),
                     clock_text(eta).c_str());
    }
    void end() {
        if (on_) std::fputc('\n', stderr);
    }

  private:
    bool on_;
    std::chrono::steady_clock::time_point t0_;
};

void write_file(const std::string& path, const std::string& text) {
    std::ofstream out(path);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + path);
}

void print_summary(const campaign::CampaignResult& r, const std::string& out) {
    for (const auto& row : r.rows) {
        const auto median = row.median_ttd_s();
        const auto max = row.max_ttd_s();
        std::printf("%-4s %-32s %-28s P_D %.2f  P_FA %.2f  TTD median %s max %s\n",
                    row.passed ? "PASS" : "FAIL", row.classname.c_str(), row.label.c_str(), row.p_detect,
                    row.p_false_alarm,
                    median ? campaign::number_text(std::round(*median * 100) / 100).c_str() : "-",
                    max ? campaign::number_text(std::round(*max * 100) / 100).c_str() : "-");
    }
    for (const auto& s : r.searches)
        std::printf("%-4s %-32s minimum detectable %s in [%s, %s]: %s\n", s.min_detectable ? "OK" : "FAIL",
                    s.classname.c_str(),
                    s.min_detectable ? campaign::number_text(*s.min_detectable).c_str() : "-",
                    campaign::number_text(s.lower).c_str(), campaign::number_text(s.upper).c_str(),
                    s.message.c_str());
    std::printf("%zu cells in %.1f s%s; results in %s\n", r.cells.size(), r.wall_s,
                r.interrupted ? " (interrupted: --resume continues)" : "", out.c_str());
}

int run(int argc, char** argv) {
    CLI::App app{"fault campaign", "hilgate campaign"};
    CampaignArgs a;
    app.add_option("CAMPAIGN", a.file, "campaign file (TOML)")->required();
    app.add_option("--out", a.out, "results folder");
    app.add_option("--junit", a.junit, "JUnit XML file");
    app.add_option("-j,--jobs", a.jobs, "worker threads");
    app.add_flag("--resume", a.resume, "continue an interrupted run");
    app.add_flag("--no-progress", a.no_progress, "no progress bar");
    if (!parse(app, argc, argv, campaign_manual())) return 0;
    const auto c = campaign::load_campaign(a.file);
    if (a.out.empty()) a.out = std::filesystem::path(a.file).stem().string() + "-results";
    if (a.junit.empty()) a.junit = (std::filesystem::path(a.out) / "junit.xml").string();
    std::filesystem::create_directories(a.out);
    const std::string journal = (std::filesystem::path(a.out) / "cells.jsonl").string();

    campaign::RunControl control;
    control.jobs = a.jobs ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
    control.stop = &g_stop;
    if (a.resume) control.resumed = campaign::read_journal(journal);
    std::ofstream log(journal, a.resume ? std::ios::app : std::ios::trunc);
    control.on_cell = [&log](const campaign::CellRecord& r) {
        log << nlohmann::json{{"id", r.id}, {"result", campaign::cell_result_json(r.result)}}.dump() << '\n';
        log.flush();
    };
    if (c.sut) {
        const auto& p = c.bench.parameters[c.sut->parameter];
        const std::string on = c.sut->topic.empty() ? p.name + " (bus " + p.source->bus + ")"
                                                    : "MQTT topic " + c.sut->topic;
        std::cerr << "the system under test judges: '" << c.sut->condition.text << "' on " << on
                  << "; cells run live in real time, one at a time"
                  << (a.jobs > 1 ? " (-j " + std::to_string(a.jobs) + " ignored)" : "") << "\n";
    }
    Progress progress(!a.no_progress && ::isatty(STDERR_FILENO));
    control.on_progress = [&progress](std::size_t done, std::size_t total) { progress(done, total); };
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
    const auto r = campaign::run_campaign(c, control);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    progress.end();

    write_file(a.junit, campaign::junit_xml(c, r));
    write_file((std::filesystem::path(a.out) / "campaign.json").string(),
               campaign::campaign_json(c, r).dump(2));
    campaign::write_sqlite((std::filesystem::path(a.out) / "campaign.db").string(), c, r);
    write_file((std::filesystem::path(a.out) / "coverage.html").string(), campaign::coverage_html(c, r));
    print_summary(r, a.out);
    return r.exit_code();
}

}  // namespace

int run_campaign(int argc, char** argv) {
    return run(argc, argv);
}

std::string campaign_manual() {
    return R"(hilgate campaign - fault matrices judged by hilgate's own validation or by the system under test,
with CI-ready results

SYNOPSIS
  hilgate campaign CAMPAIGN.toml [--out DIR] [--junit FILE.xml] [-j N] [--resume] [--no-progress]

DESCRIPTION
  Runs every cell of a fault matrix (fault type x target x magnitude x start time, once per seed) and
  judges it against its acceptance. Each cell runs the bench's truth and sensor models on the model tick,
  the emulated sensors as their buses deliver them (the engine's transmit schedule, the label's BNR/BCD
  resolution and SSM, CANaerospace types, Modbus poll periods) and the same Channel / References
  validation as `hilgate run` and `hilgate replay`, in-process and as fast as possible: no ptys, no
  sockets. Every parameter of the bench must come from an emulated bus. Cells run on N worker threads (-j;
  the searches bisect beside the matrix in the same N slots).

  A row (one fault at one magnitude and start time, over the seeds) passes when its probability of
  detection within max_ttd_s reaches p_detect and no cell has more false alarms than allowed. A cell fails
  for a false alarm, or for a missed or late detection when its row misses p_detect; it is an error when it
  could not run or its fault never changed what the bus delivered; it is skipped when its fault starts after
  the run ends (or Ctrl-C stopped the campaign before it ran).

  A [[search]] bisects the magnitude between from and to until the interval is within resolution: the
  smallest magnitude detected within within_s at p_detect over the seeds, with its interval.

THE SYSTEM UNDER TEST AS THE JUDGE
  With a [sut] table, each cell runs the bench live in real time (the engine of `hilgate run`, its buses
  opened, the cell's fault injected), and its detection is the system under test reacting: the first time
  `condition` turns true on the SUT's output after the injection. The SUT's output is a [[parameter]] with a
  source and no model, on a bus the SUT writes (not an emulated one), or an MQTT topic on the bench's
  broker ([mqtt]; the cell publishes the bench there as `hilgate run` does):
  [sut]
  parameter = "sut_monitor"            # e.g. source = { bus = "sut-out", label = "270", equipment = "sut" }
  # topic = "sut/alarm"                # or: its messages, a number, true/false or JSON {"value": ...}
  condition = "ssm == failure_warning" # or "ssm != normal", "bit 12 == 1", "value > 0" (<, <=, >=, ==, !=)
  window_s = 10                        # how long after the injection (default: the row's for_s)
  An SSM condition reads the word's SSM by its label's table (ARINC-429 sources only); bit N is the ARINC
  bit number on ARINC-429 (1..32) and the raw bit from 0 elsewhere; value is in the parameter's SI unit.
  The cell ends at the reaction or window_s after the injection. Turning true before the injection (or
  from the first word) is a false alarm; no word from the SUT's bus at all, or a broker not reached, is a
  rig error. The evidence gives hilgate's own detection of the same fault beside the SUT's. Cells run one
  at a time (-j is ignored), each with its buses opened anew: a SUT on a virtual bus (pty) reopens it.
  Ctrl-C stops the running cell. examples/campaign-sut.toml on examples/sut-bench.toml is a whole one.

THE CAMPAIGN FILE
  include = ["demo.toml"]            # the run configuration (its own [[fault]]s are not injected)
  [campaign]
  name = "demo faults"
  seeds = [1, 2, 3]                  # or repeats = 3 (seeds 1..3); the run seed of each cell
  duration_s = 680                   # default: the bench's [bench] duration_s
  [acceptance]                       # defaults for every row
  max_ttd_s = 10                     # seconds from injection to FAILED
  false_alarms = 0                   # FAILED transitions no fault explains, per cell
  p_detect = 1.0                     # required fraction of seeds detected in time
  [[matrix]]
  target = "baro.altitude_m"         # or targets = ["...", "..."]: <sensor>.<output>
  type = "drift"                     # any [[fault]] type
  magnitudes = [1.0, 3.0, 5.0]       # the type's key: drift rate_per_s, bias/noise/scale/spike value,
                                     # ssm ssm, delay delay_s; magnitude_key = "..." for another
  start_s = [160]                    # one or more
  for_s = 60                         # the fault's window (default 60)
  fault = { }                        # further [[fault]] keys
  acceptance = { max_ttd_s = 20 }    # overrides for this row
  [[search]]
  target = "baro.altitude_m"
  type = "bias"
  from = 0.5
  to = 40
  resolution = 0.25
  within_s = 30
  start_s = 160
  `hilgate check CAMPAIGN.toml` validates it (every generated fault too) at file:line.

OUTPUTS (in --out DIR, default <campaign>-results)
  junit.xml      a testsuite per target parameter; a testcase per cell, classname <parameter>.<type>,
                 name "rate=3.0 start=160.0 seed=2", time in seconds, <failure>, <error>, <skipped>, and
                 the evidence (injection, applied on the bus, detection and why, false alarms) in system-out;
                 a testcase per search
  campaign.json  every cell and row: injection and applied times, detection time and reason, P_D, P_FA,
                 the time-to-detect distribution, the searches with their probes
  campaign.db    the same as SQLite tables rows, cells, searches
  coverage.html  fault type x target coloured by P_D, median / max time to detect, false alarms, and the
                 minimum-detectable table
  cells.jsonl    the journal: Ctrl-C stops after the running cells (a live SUT cell at once, unjournaled),
                 writes everything done so far, and `--resume` judges only the cells the journal does not hold

EXIT STATUS
  0 every row and search passed, 1 a row failed, a search found nothing or the run was interrupted,
  2 bad input (the campaign file, the bench or the command line).
)";
}

}  // namespace hilgate::cli
