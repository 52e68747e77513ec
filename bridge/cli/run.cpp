// `hilgate run CONFIG`, `hilgate demo`, `hilgate check CONFIG`: the bridge engine from the command line.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <sys/wait.h>
#include <unistd.h>
#include <csignal>
#include <functional>

#include "bridge/campaign/campaign_config.hpp"
#include "bridge/cli/command.hpp"
#include "bridge/config/toml_reader.hpp"
#include "bridge/engine/control.hpp"
#include "bridge/config/model_config.hpp"
#include "bridge/engine/engine.hpp"
#include "bridge/engine/status_view.hpp"
#include "bridge/engine/summary.hpp"
#include "bridge/record/sqlite_db.hpp"
#include "bridge/record/sqlite_recorder.hpp"
#include "bridge/mqtt/mqtt_publisher.hpp"
#include "bridge/report/html_report.hpp"
#include "bridge/web/engine_link.hpp"
#include "bridge/web/web_access.hpp"
#include "drivers/sched/cpu_list.hpp"
#include "drivers/sched/placement.hpp"
#include <chrono>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>

namespace hilgate::cli {

extern const std::string_view kDemoToml;
extern const std::string_view kClosedLoopToml;
std::string run_manual();
std::string demo_manual();
std::string check_manual();

namespace {

struct EngineOptions {
    double duration_s = -1;
    double speed = -1;
    bool no_status = false;
    std::string record;  // empty: <run_dir>/<bench>-<UTC time>.db
    bool no_record = false;
    std::string control;
    std::string web;  // [ADDR:]PORT
    void add_to(CLI::App& app) {
        app.add_option("--web", web, "serve the live web console on [ADDR:]PORT (default address 127.0.0.1)");
        app.add_option("--record", record, "record the run into this SQLite file (default: [bench] run_dir)");
        app.add_flag("--no-record", no_record, "do not record (no record, no report)");
        app.add_option("--control", control, "control socket for `hilgate ctl` (default: [bench] control_socket)");
        app.add_option("--duration", duration_s, "simulation seconds to run (default: [bench] duration_s)");
        app.add_option("--speed", speed, "simulation seconds per wall second (default: [bench] speed)");
        app.add_flag("--no-status", no_status, "no live table; a one-line heartbeat every few seconds");
    }
};

std::string default_record_path(const config::BridgeConfig& config) {
    const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", std::gmtime(&now));
    return (std::filesystem::path(config.bench.run_dir) / (config.bench.name + "-" + stamp + ".db")).string();
}

// The HTML report and its JSON summary beside the record: RUN.db -> RUN.html, RUN.json.
void write_report(const std::string& db_path) {
    record::Database db(db_path, record::Database::Mode::read_only);
    const report::ReportOptions options;
    const auto run = report::load_run(db, options);
    const auto base = std::filesystem::path(db_path).replace_extension("");
    std::ofstream(base.string() + ".html") << report::html_report(run, options);
    std::ofstream(base.string() + ".json") << report::json_summary(run, options).dump(2) << '\n';
}

void check_cpus(const config::BridgeConfig& config, std::string_view key, const std::vector<int>& cpus) {
    if (auto ok = sched::check_cpus(cpus); !ok)
        throw std::runtime_error(config.path + ": [bench] " + std::string(key) + ": " + ok.error());
}

// Runs the engine with a live status: a full-screen table on a terminal, a heartbeat line otherwise.
// `extra_verdict`: a built-in bench's own condition on top of the summary's (the closed loop's stimulus fault).
int run_engine(config::BridgeConfig config, const EngineOptions& options, bool verdict_sets_exit,
               const std::function<bool(const engine::Engine&)>& extra_verdict = {}, bool demo_hint = false) {
    engine::RunOptions run;
    run.duration_s = options.duration_s;
    run.speed = options.speed;
    if (!options.control.empty()) config.bench.control_socket = options.control;
    if (!options.web.empty()) {
        const auto address = web::parse_listen_address(options.web);
        if (!address) throw std::invalid_argument("--web: " + address.error());
        if (!config.web) config.web.emplace();
        config.web->address = address->host;
        config.web->port = address->port;
    }
    // Before any thread exists (bus servers, pollers, the recorder, MQTT): they inherit the blocked mask, so
    // Ctrl-C reaches the engine's signalfd and the run ends cleanly instead of killing the process mid-record.
    engine::EventLoop::block_stop_signals();
    check_cpus(config, "worker_cpus", config.bench.worker_cpus);
    check_cpus(config, "frame_path_cpus", config.bench.frame_path_cpus);
    // Before the first worker starts. Without worker_cpus they keep the CPUs the process started with, also
    // those started later by a pinned frame path.
    sched::set_worker_cpus(config.bench.worker_cpus.empty() ? sched::this_thread_cpus() : config.bench.worker_cpus);
    engine::Engine e(config, run);
    std::unique_ptr<record::SqliteRecorder> recorder;
    std::string db_path;
    if (!options.no_record) {
        db_path = options.record.empty() ? default_record_path(config) : options.record;
        if (const auto dir = std::filesystem::path(db_path).parent_path(); !dir.empty())
            std::filesystem::create_directories(dir);
        record::RecorderOptions record_options;
        record_options.stop_on_write_failure = config.record.on_write_failure == config::OnWriteFailure::stop;
        if (record_options.stop_on_write_failure)  // from the writer thread: the engine stops on its own
            record_options.on_write_failure = [&e] { e.post([&e] { e.request_stop(); }); };
        recorder = record::SqliteRecorder::open(db_path, config, record_options);
        e.add_observer(recorder.get());
    }
    std::unique_ptr<mqtt::MqttPublisher> mqtt;
    if (config.mqtt) {
        mqtt = std::make_unique<mqtt::MqttPublisher>(
            config, [&e](std::string_view r) { return engine::handle_control(e, r); },
            [&e, &mqtt] { e.post([&mqtt] { mqtt->run_commands(); }); });
        e.add_observer(mqtt.get());
    }
    // After the other observers; destroyed before the engine, on this thread, once the loop has stopped.
    std::unique_ptr<web::WebConsole> console;
    std::string console_line;
    if (config.web) {
        console = web::start_console(e, config, *config.web);
        console_line = "web console: " + console->url();
    }
    const bool tty = isatty(STDOUT_FILENO) && !options.no_status;
    int beat = 0;
    const int beat_every = std::max(1, static_cast<int>(config.bench.status_rate_hz * 5));
    e.on_status([&] {
        if (tty) std::cout << "\x1b[H\x1b[2J" << engine::status_table(e) << console_line << std::flush;
        else if (++beat % beat_every == 0) std::cout << engine::status_line(e) << std::endl;
    });
    std::cerr << "hilgate: bench '" << config.bench.name << "' running";
    if (config.bench.duration_s > 0 || options.duration_s > 0) std::cerr << " (Ctrl-C stops early)";
    std::cerr << '\n';
    for (const auto& p : e.ports()) std::cerr << "  bus " << p->config().name << ": " << p->describe() << '\n';
    if (mqtt) std::cerr << "  mqtt: " << mqtt->describe() << '\n';
    if (console) std::cerr << console_line << std::endl;
    else if (demo_hint) std::cerr << "  (hilgate demo --web 8080 serves this run live to a browser: the console's address is printed here)\n";
    if (const auto& b = config.bench; !b.frame_path_cpus.empty() || !b.worker_cpus.empty() || b.frame_path_priority) {
        const auto cpus = [](const std::vector<int>& c) { return c.empty() ? "any" : sched::to_cpu_list(c); };
        std::cerr << "  threads: frame path on CPU " << cpus(b.frame_path_cpus)
                  << (b.frame_path_priority ? " at SCHED_FIFO " + std::to_string(b.frame_path_priority) : "")
                  << ", workers on CPU " << cpus(b.worker_cpus) << '\n';
    }
    if (auto pinned = sched::pin_this_thread(config.bench.frame_path_cpus); !pinned)
        throw std::runtime_error(config.path + ": [bench] frame_path_cpus: " + pinned.error());
    if (auto fifo = sched::set_fifo_priority(config.bench.frame_path_priority); !fifo)
        throw std::runtime_error(config.path + ": [bench] frame_path_priority: " + fifo.error());
    e.run();
    std::cout << (tty ? "\x1b[H\x1b[2J" : "") << engine::status_table(e) << '\n';
    auto summary = engine::summarise(e);
    const bool record_stopped = recorder && recorder->failed() && config.record.on_write_failure == config::OnWriteFailure::stop;
    if (e.interrupted() || record_stopped) summary.stopped_early();
    std::cout << summary.text() << engine::substitutions_text(e);
    if (!e.stimuli().empty()) {
        const auto faults = e.stimuli().faults();
        std::cout << "Stimulus faults (the sensors they feed were not judged meanwhile): "
                  << (faults.empty() ? "none" : "") << '\n';
        for (const auto& f : faults) std::cout << "  " << f << '\n';
    }
    if (e.interrupted()) std::cout << "(stopped by signal at t = " << e.now_s() << " s)\n";
    if (record_stopped)
        std::cout << "(stopped at t = " << e.now_s() << " s: the record could not be written, [record] "
                  << "on_write_failure = \"stop\")\n";
    if (console) {
        const nlohmann::ordered_json end{{"verdict", summary.verdict()}, {"summary", summary.text()},
                                         {"state", nlohmann::ordered_json::parse(web::state_json(e))}};
        console->finish(end.dump());
    }
    if (mqtt) {
        const auto c = mqtt->counters();
        std::cout << "MQTT: " << c.published << " published, " << c.throttled << " throttled, " << c.dropped
                  << " dropped, " << c.not_connected << " refused while not connected; " << c.connects
                  << " connects, " << c.disconnects << " disconnects, " << c.commands << " commands\n";
    }
    if (recorder) {
        try {
            recorder->finish(e, summary);
        } catch (const record::RecordError& err) {  // disk full: what was committed stays readable
            const auto c = recorder->counters();
            std::cerr << "hilgate: the record could not be finished (" << err.what() << "): it holds "
                      << c.samples_written << " samples committed before the failure (up to t = "
                      << recorder->committed_until_s() << " s), " << c.samples_unwritten << " unwritten, "
                      << c.samples_dropped << " dropped; no report\n";
            return 1;
        }
        const auto c = recorder->counters();
        if (c.write_errors) {  // finished after all, but with a hole: say so, no report of a partial run
            std::cerr << "hilgate: the record is incomplete (" << recorder->failure() << "): "
                      << c.samples_unwritten << " samples and " << c.frames_unwritten
                      << " frames were not written; no report\n";
            return 1;
        }
        write_report(db_path);
        const auto base = std::filesystem::path(db_path).replace_extension("").string();
        std::cout << "Record: " << db_path << " (" << c.samples_written << " samples, " << c.samples_dropped
                  << " dropped)\nReport: " << base << ".html, " << base << ".json\n";
    }
    const bool pass = summary.verdict() == "PASS" && (!extra_verdict || extra_verdict(e));
    return verdict_sets_exit && !pass ? 1 : 0;
}

int run(int argc, char** argv) {
    CLI::App app{"run a bench", "hilgate run"};
    std::string path;
    EngineOptions options;
    app.add_option("CONFIG", path, "bench configuration (TOML)")->required();
    options.add_to(app);
    if (!parse(app, argc, argv, run_manual())) return 0;
    const auto config = config::load_bridge_config(path);
    return run_engine(config, options, false);
}

config::BridgeConfig demo_config(std::string_view toml_text, const std::string& name) {
    std::filesystem::create_directories("/tmp/hilgate-demo");
    return config::parse_bridge_config(toml::parse(toml_text, std::string_view(name)), name);
}

// The closed-loop bench's test set: `hilgate emulate testset` as a child, with a scripted leak, at the bench's
// speed. Ended (SIGTERM) when the run is over.
class EmulatedTestSet {
  public:
    explicit EmulatedTestSet(double speed) {
        const std::string s = std::to_string(speed);
        std::vector<std::string> args{"hilgate", "emulate", "testset", "--tcp", "127.0.0.1:15025",
                                      "--profile", "druck-adts405", "--speed", s, "--quiet",
                                      "--leak", "200", "--fault-at", "110", "--fault-for", "30"};
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        pid_ = ::fork();
        if (pid_ == 0) {
            ::execv("/proc/self/exe", argv.data());
            ::_exit(127);
        }
        if (pid_ < 0) throw std::runtime_error("cannot start the emulated test set");
    }
    ~EmulatedTestSet() {
        ::kill(pid_, SIGTERM);
        int status = 0;
        ::waitpid(pid_, &status, 0);
    }

  private:
    pid_t pid_;
};

int demo(int argc, char** argv) {
    CLI::App app{"run the built-in default bench", "hilgate demo"};
    EngineOptions options;
    bool print = false;
    std::string bench = "default";
    options.add_to(app);
    app.add_flag("--print-config", print, "print the built-in configuration and exit");
    app.add_option("--bench", bench, "default | closed-loop")->check(CLI::IsMember({"default", "closed-loop"}));
    if (!parse(app, argc, argv, demo_manual())) return 0;
    const bool closed = bench == "closed-loop";
    if (print) {
        std::cout << (closed ? kClosedLoopToml : kDemoToml);
        return 0;
    }
    if (!closed) return run_engine(demo_config(kDemoToml, "<built-in demo.toml>"), options, true, {}, true);
    auto config = demo_config(kClosedLoopToml, "<built-in closed-loop.toml>");
    const EmulatedTestSet test_set(options.speed > 0 ? options.speed : config.bench.speed);
    // Passes when the scripted test-set leak shows as a stimulus fault (and, through the summary, the air
    // data computer's own fault is detected with nothing healthy declared failed).
    return run_engine(
        config, options, true,
        [](const engine::Engine& e) {
            for (const auto& f : e.stimuli().faults())
                if (f.starts_with("adts.altitude did not settle")) return true;
            std::cout << "closed loop: the test set's scripted leak was not seen as a stimulus fault\n";
            return false;
        },
        true);
}

int check(int argc, char** argv) {
    CLI::App app{"check a configuration", "hilgate check"};
    std::string path;
    app.add_option("CONFIG", path, "bench configuration (TOML)")->required();
    if (!parse(app, argc, argv, check_manual())) return 0;
    if (campaign::is_campaign_file(path)) {
        const auto c = campaign::load_campaign(path);
        std::cout << path << ": OK: campaign on bench '" << c.bench.bench.name << "', " << c.rows.size()
                  << " rows x " << c.seeds.size() << " seeds, " << c.searches.size() << " searches\n";
        return 0;
    }
    const auto config = config::load_bridge_config(path);
    engine::RunOptions dry;
    dry.open_devices = false;
    const engine::Engine e(config, dry);
    // Every [[fault]], also those waiting for a condition or an event (they have no window yet).
    const auto faults = config::parse_model_config(config.document, config.path);
    std::cout << path << ": OK: " << config.buses.size() << " buses, " << config.parameters.size() << " parameters, "
              << faults.faults.size() + faults.bus_faults.size() << " faults\n";
    return 0;
}

}  // namespace

int run_run(int argc, char** argv) { return run(argc, argv); }
int run_demo(int argc, char** argv) { return demo(argc, argv); }
int run_check(int argc, char** argv) { return check(argc, argv); }

std::string run_manual() {
    return R"(hilgate run - run a bench: read sensors, validate against the models, correct, fault, republish

SYNOPSIS
  hilgate run CONFIG [--duration S] [--speed X] [--no-status] [--record FILE | --no-record] [--control SOCKET]
              [--web [ADDR:]PORT]

DESCRIPTION
  Opens every bus of CONFIG, steps the truth source and the sensor models, and for every parameter:
  decodes the measurement, compares it with its model's reference (residual, test ratio r^2/(k^2 sigma^2),
  health OK/SUSPECT/FAILED), removes the learnt bias, substitutes when FAILED (a [[fusion]] of the other
  sensors - baro + radio altimeter, INS + GNSS - where one is configured, else the reference), applies the
  fault campaign and republishes on the configured buses. On a terminal a live table shows every
  parameter and bus counter; otherwise a heartbeat line is printed every few seconds. At the end (the
  [bench] duration, or Ctrl-C / SIGTERM) the final table and the fault/detection summary are printed.

  Modes are configuration: emulated buses (emulate = true) make a simulation; sources without publish
  make a validation run; sources with publish make a man-in-the-middle gateway.
  See examples/demo.toml (also `hilgate demo --print-config`) for every section, and `hilgate help config`
  (docs/configuration.md) for every key.

  Threads: the event loop (frames in, decisions, frames out) is the main thread; the recorder's writer,
  MQTT and the Modbus pollers and servers are worker threads named hg-* (see them with top -H). On a bench
  PC, [bench] frame_path_cpus and worker_cpus (CPU lists: "2", "2-3,5") keep them apart, and
  frame_path_priority = 1..99 runs the event loop at SCHED_FIFO (root or CAP_SYS_NICE). A CPU the
  machine does not have, or a priority not permitted, stops the run at start with exit 2.

RECORD
  The run is recorded into one SQLite file (--record FILE, else [bench] run_dir), with an HTML report
  beside it. When SQLite refuses a batch (the disk is full) the run says so once on stderr, and
  `hilgate ctl SOCKET status` shows "record": {"state": "failed", "error", "committed_until_s" (where the
  record ends), samples_/frames_written, _unwritten, _dropped, write_errors}; "state" is "recording" before.
  The record stays readable up to the failure. What happens next is the [record] table's choice:
    [record]
    on_write_failure = "continue"   # default: the run goes on, what is not written is counted
    on_write_failure = "stop"       # the run stops cleanly (summary printed) as if its duration ended
  Either way the run then exits 1: the record could not be finished (meta.complete = 0), no report.

SERIAL PORTS
  An a429 bus on a real port (port = "/dev/ttyUSB0") must be there at start; when it is unplugged later,
  the run goes on and reopens it with backoff from 100 ms doubling up to reopen_max_ms (default 5000;
  10..600000). The bus counts disconnects, reopens, failed_opens, bytes_dropped_unplugged (writes while
  away) and shows connected = 0/1; a frame cut short by the unplug is a framing error, never a word.

WEB CONSOLE
  --web [ADDR:]PORT (or a [web] table: address, port, token_file, token_env, stream_hz,
  history_s) serves the run live to a browser on worker threads named hg-web, and prints one line
  `web console: http://ADDR:PORT/?token=TOKEN`. It binds 127.0.0.1 unless told otherwise; another
  address needs a token of your own (token_file, token_env or HILGATE_WEB_TOKEN). GET /api/status is
  `hilgate ctl SOCKET status`; POST /api/inject and /api/clear take ctl's syntax with
  Authorization: Bearer TOKEN; GET /api/stream is server-sent events. See docs/web-console.md.

EXIT STATUS
  0 the run ended; 1 the record could not be written or finished; 2 the configuration is wrong
  (file:line: message) or a device cannot be opened.
)";
}

std::string demo_manual() {
    return R"(hilgate demo - the built-in default bench, no hardware needed

SYNOPSIS
  hilgate demo [--bench default|closed-loop] [--duration S] [--speed X] [--no-status] [--print-config]
               [--web [ADDR:]PORT]

DESCRIPTION
  Creates virtual ARINC-429 buses (ptys under /tmp/hilgate-demo/), plays air data, barometric and radio
  altimeters, heading system, Doppler, GNSS and INS from the sensor models along the built-in flight
  (take-off, climb, turns, cruise, descent, approach), validates every parameter read back from the buses
  against its reference model, injects a scripted fault campaign, corrects and republishes on
  /tmp/hilgate-demo/a429-out (open it with `hilgate monitor a429 /tmp/hilgate-demo/a429-out --framing cobs`).
  The run ends with a summary: every injected fault and its time to detect, and any false alarm.
  --web 8080 serves the run live to a browser (the address with its token is printed at start-up):
  the parameter table, per-parameter plots, the fault panel and the bus counters.

  --bench closed-loop closes the loop through bench equipment (examples/closed-loop.toml): the flight
  commands an emulated Druck ADTS 405 test set over SCPI on 127.0.0.1:15025 (`hilgate emulate testset`,
  started as a child), whose measured pressures become the truth of the models; the air data computer on a
  pty is validated against what the test set applied, with its validation paused while the test set is
  not at its set-point. A scripted test-set leak (t = 110-140 s) must show as a stimulus fault, and the
  air data computer's scripted airspeed bias must still be detected. The test set is sent to ground at
  the end, on Ctrl-C and on SIGTERM.

EXIT STATUS
  0 every fault was detected and no healthy parameter was declared failed (closed loop: and the test-set
  leak was reported as a stimulus fault); 1 otherwise; 2 bad options.
)";
}

std::string check_manual() {
    return R"(hilgate check - validate a configuration without opening any device

SYNOPSIS
  hilgate check CONFIG

DESCRIPTION
  Parses CONFIG and its includes, checks every section, binding, label and model reference, and prints
  one line. Every problem is reported as file:line: message. A campaign file (one with a [campaign]
  table, see `hilgate help campaign`) is checked as a campaign: its bench, and every fault its matrix and
  searches generate, each error at the [[matrix]] or [[search]] entry.

EXIT STATUS
  0 the configuration is valid; 2 it is not.
)";
}

}  // namespace hilgate::cli
