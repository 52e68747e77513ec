// `hilgate replay RUN.db | FILE.log [--speed X | --as-fast-as-possible] [--onto CONFIG]`: a recorded run
// re-validated against the models (the recorded configuration, or CONFIG with changed parameters) into a new
// record and report; or a candump log played onto the CAN buses of CONFIG with its original timing.
#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "bridge/cli/command.hpp"
#include "bridge/config/bridge_config.hpp"
#include "bridge/config/toml_reader.hpp"
#include "bridge/record/sqlite_db.hpp"
#include "bridge/record/sqlite_recorder.hpp"
#include "bridge/replay/can_log_player.hpp"
#include "bridge/replay/recording.hpp"
#include "bridge/replay/replayer.hpp"
#include "bridge/report/html_report.hpp"
#include "drivers/socketcan/socketcan_bus.hpp"

namespace hilgate::cli {

std::string replay_manual();

namespace {

using Clock = std::chrono::steady_clock;

struct ReplayArgs {
    std::string input, onto, out;
    double speed = 0;  // 0: as fast as possible
    bool no_record = false;
};

config::BridgeConfig config_for(const ReplayArgs& args, const replay::RecordingInfo& info) {
    if (!args.onto.empty()) return config::load_bridge_config(args.onto);
    // Named as the run named it, so relative paths in it (DBC files, CSV flights) resolve as they did live.
    const std::string source =
        info.config_path.empty() ? "<config recorded in " + args.input + ">" : info.config_path;
    return config::parse_bridge_config(toml::parse(info.config_text, std::string_view(source)), source);
}

std::string default_out(const std::string& input) {
    auto p = std::filesystem::path(input);
    return (p.parent_path() / (p.stem().string() + "-replay.db")).string();
}

record::RunTotals totals_of(const replay::Replayer& r) {
    record::RunTotals t;
    t.end_s = r.now_s();
    t.windows = r.windows();
    t.counters.push_back({"engine", "model_steps", r.model_steps()});
    t.counters.push_back({"replay", "samples", r.samples()});
    t.counters.push_back({"replay", "skipped_unknown_parameter", r.skipped()});
    record::add_parameter_counters(t, r.channels());
    return t;
}

int replay_record(const ReplayArgs& args) {
    record::Database in(args.input, record::Database::Mode::read_only);
    const auto info = replay::read_info(in);
    const auto config = config_for(args, info);
    replay::Replayer replayer(config, info.windows);
    replayer.set_stimulus(replay::RecordedStimulus(in, config));
    std::unique_ptr<record::SqliteRecorder> recorder;
    const std::string out = args.out.empty() ? default_out(args.input) : args.out;
    if (!args.no_record) {
        record::RecorderOptions options;
        options.wait_when_full = true;  // offline: the replay waits for the writer rather than dropping
        recorder = record::SqliteRecorder::open(out, config, options);
        replayer.add_observer(recorder.get());
    }
    std::cerr << "hilgate replay: " << info.samples << " samples of bench '" << info.bench << "' ("
              << info.end_s << " s) against "
              << (args.onto.empty() ? "the recorded configuration" : args.onto)
              << (args.speed > 0 ? "" : ", as fast as possible") << '\n';
    std::uint64_t changed = 0;
    const auto start = Clock::now();
    replay::for_each_sample(in, [&](const replay::RecordedSample& s) {
        if (args.speed > 0)
            std::this_thread::sleep_until(start +
                                          std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(s.t_capture_s / args.speed)));
        replayer.feed(s);
        if (s.parameter < replayer.channels().size() &&
            static_cast<std::uint8_t>(replayer.channels()[s.parameter].validator().health()) != s.health)
            ++changed;
    });
    replayer.finish(info.end_s);
    const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
    const auto summary = replayer.summary();
    std::cout << summary.text();
    std::cout << "Replayed " << replayer.samples() << " samples in " << wall_s << " s ("
              << static_cast<std::uint64_t>(static_cast<double>(replayer.samples()) / std::max(wall_s, 1e-9))
              << " samples/s); health differs from the record on " << changed << " samples\n";
    if (!config.stimuli.empty())
        std::cout << "Stimulus: " << replayer.stimulus_readbacks() << " recorded readbacks were the truth\n";
    if (recorder) {
        recorder->finish(totals_of(replayer), summary);
        record::Database db(out, record::Database::Mode::create);
        db.prepare("INSERT OR REPLACE INTO meta(key, value) VALUES('replay_of', ?)")
            .bind(1, args.input)
            .exec();
        const auto base = report::write_report_beside(out);
        std::cout << "Record: " << out << "\nReport: " << base << ".html, " << base << ".json\n";
    }
    return summary.verdict() == "PASS" ? 0 : 1;
}

// The CAN buses of CONFIG as SocketCAN interfaces, routed by the log's interface names.
int replay_log(const ReplayArgs& args) {
    if (args.onto.empty()) throw UsageError("a candump log is replayed onto buses: give --onto CONFIG");
    std::ifstream log(args.input);
    if (!log) throw UsageError(args.input + ": cannot read");
    const auto config = config::load_bridge_config(args.onto);
    std::vector<std::unique_ptr<can::SocketCanBus>> buses;
    std::vector<replay::CanRoute> routes;
    for (const auto& b : config.buses) {
        if (b.kind != config::BusKind::can) continue;
        const std::string iface = b.extra["interface"].value_or(b.name);
        auto bus = can::SocketCanBus::open(iface);
        if (!bus)
            throw config::ConfigError(b.file, b.line,
                                      "bus '" + b.name + "': cannot open CAN interface '" + iface +
                                          "': " + std::string(can::to_string(bus.error().code)));
        routes.push_back({iface, bus->get()});
        buses.push_back(std::move(*bus));
    }
    if (routes.empty()) throw UsageError(args.onto + ": no kind = \"can\" bus to replay onto");
    if (routes.size() == 1) routes[0].log_interface.clear();  // one bus takes every interface of the log
    const auto start = Clock::now();
    replay::CanLogPlayer player(routes, [&](double s) {
        std::this_thread::sleep_until(
            start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)));
    });
    const auto c = player.play(log, args.speed);
    std::cout << "Replayed " << c.frames_sent << " frames of " << c.lines << " lines onto " << routes.size()
              << " bus(es) in " << std::chrono::duration<double>(Clock::now() - start).count() << " s; "
              << c.send_errors << " send errors, " << c.unrouted << " unrouted, " << c.bad_lines
              << " bad lines";
    if (c.first_bad_line) std::cout << " (first at line " << c.first_bad_line << ")";
    std::cout << '\n';
    return c.send_errors || c.bad_lines ? 1 : 0;
}

}  // namespace

int run_replay(int argc, char** argv) {
    CLI::App app{"replay a recording", "hilgate replay"};
    ReplayArgs args;
    bool fast = false;
    app.add_option("INPUT", args.input, "RUN.db (a hilgate record) or FILE.log (a candump log)")->required();
    auto* speed =
        app.add_option("--speed", args.speed, "recorded seconds per wall second")->check(CLI::PositiveNumber);
    app.add_flag("--as-fast-as-possible", fast, "no pacing")->excludes(speed);
    app.add_option("--onto", args.onto, "the configuration to validate against / the buses to play onto");
    app.add_option("--out", args.out, "RUN.db: the new record (default INPUT-replay.db beside INPUT)");
    app.add_flag("--no-record", args.no_record, "RUN.db: print the summary only");
    if (!parse(app, argc, argv, replay_manual())) return 0;
    if (!std::filesystem::is_regular_file(args.input)) throw UsageError(args.input + ": no such file");
    std::ifstream probe(args.input, std::ios::binary);
    char magic[16] = {};
    probe.read(magic, sizeof magic);
    if (std::string_view(magic, 15) == "SQLite format 3") return replay_record(args);
    if (args.speed == 0 && !fast) args.speed = 1;  // a log goes onto buses with its original timing
    return replay_log(args);
}

std::string replay_manual() {
    return R"(hilgate replay - re-validate a recorded run, or play a candump log onto CAN buses

SYNOPSIS
  hilgate replay RUN.db [--onto CONFIG] [--speed X | --as-fast-as-possible] [--out NEW.db] [--no-record]
  hilgate replay FILE.log --onto CONFIG [--speed X | --as-fast-as-possible]

DESCRIPTION
  RUN.db: every recorded measurement (value, raw word, capture time) goes in arrival order through the same
  validation as a live run: the sensor models are stepped on the model tick up to each capture time, the
  reference at the capture time, residual, test ratio, health, bias correction and the decision. The models
  and validation settings are those recorded in RUN.db, or CONFIG's (--onto) to try changed model
  parameters, gates or confirmation times on the same data. The fault windows are the recorded ones (what
  was injected). The result is a new record (default INPUT-replay.db) with its HTML report and JSON summary,
  and the summary on stdout with the number of samples whose health differs from the recording. With the
  recorded configuration the replay reproduces the run's decisions. Default pacing: as fast as possible;
  --speed X paces the samples at X recorded seconds per wall second.
  ARINC-429 sources get their SSM, parity and resolution from the raw word and the label database; CAN
  (CANaerospace or DBC signals) and Modbus sources the resolution and intervals of their binding, and CAN
  NODATA / ERROR their status. Relative paths in the recorded configuration (DBC files, CSV flights)
  resolve against the directory of the configuration the run was started with. Values sent while a
  source was silent (samples.silent) are not measurements: replay's own ticks send them again.

  FILE.log: a can-utils log (candump -l, hilgate export --candump, other tools) is sent onto the kind = "can"
  buses of CONFIG (SocketCAN, the bus's interface key) with the log's timing (default --speed 1). A log
  interface is routed to the bus of the same interface name; with one CAN bus every frame goes to it.
  Comment lines are skipped; a line that does not parse is counted and skipped.

OPTIONS
  --onto CONFIG            configuration to validate against (RUN.db) or to play onto (FILE.log)
  --speed X                recorded seconds per wall second (> 0)
  --as-fast-as-possible    no pacing
  --out NEW.db             the new record (RUN.db input)
  --no-record              no new record or report (RUN.db input)

EXAMPLES
  hilgate replay runs/demo.db
  hilgate replay runs/demo.db --onto bench-wider-gates.toml --out /tmp/wider.db
  hilgate export runs/can.db --candump /tmp/can.log && hilgate replay /tmp/can.log --onto can-bench.toml

EXIT STATUS
  0 replayed (RUN.db: every fault detected, no false alarm); 1 RUN.db: the replay's verdict is FAIL,
  FILE.log: frames could not be sent or lines did not parse; 2 bad options, configuration or input.
)";
}

}  // namespace hilgate::cli
