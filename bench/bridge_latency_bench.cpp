// Two programs in one. Without --harness: Google Benchmark of the protocol work one republished ARINC-429
// word costs (COBS frame in -> word -> engineering value -> word -> COBS frame out), no engine.
// With --harness --hilgate PATH: the end-to-end latency harness of the bridge under the full-bench load. It
// creates 2 x N ptys, writes a `hilgate run` configuration whose ARINC-429 buses are those ptys (`port =
// /dev/pts/K`, not emulated), plays N converters (COBS framing) at the full high-speed bus rate from a real
// label schedule, reads the republished words back, matches them (channel + whole word, per label stream in
// order) and prints latency p50 / p99 / max (pty write -> pty read), hilgate's CPU (utime + stime from /proc
// over the measured window) and loss (words in the measured window never seen out). Beside them, as load:
// CAN buses with emulated sensors republished onto readback buses, and Modbus devices (external `hilgate
// emulate modbus` peers) polled and republished on a Modbus server (bench/bridge_latency_load.hpp). hilgate
// is stopped with SIGINT; its exit code and summary are checked. Runs --runs times per record mode (on, off,
// interleaved) and prints medians and ranges; with --web-clients N, console off and on (`--web`, N /api/stream
// readers), not recording. See bench/bridge_latency_schedule.toml for the schedule.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/bridge_latency_a429.hpp"
#include "bench/bridge_latency_load.hpp"
#include "bench/bridge_latency_match.hpp"
#include "drivers/arinc429/codec.hpp"
#include "drivers/arinc429/framer_cobs.hpp"
#include "drivers/arinc429/label_db.hpp"
#include "drivers/sched/cpu_list.hpp"

using namespace hilgate;
using namespace hilgate::bench;

namespace {

// ---- the micro benchmark ----

void BM_CobsRepublishWord(benchmark::State& state) {
    const auto& db = a429::LabelDb::builtin();
    const a429::LabelDef* def = db.find(0324, "irs");
    a429::CobsTimestampFramer in, out;
    std::array<std::byte, 16> frame{}, reframe{};
    in.encode({*a429::encode(*def, 12.5, 1), 0, 1234}, frame);
    struct Sink final : a429::WordSink {
        const a429::LabelDef* def;
        a429::CobsTimestampFramer* out;
        std::array<std::byte, 16>* reframe;
        std::size_t bytes = 0;
        void on_word(const a429::ReceivedWord& w) override {
            const double v = *a429::decode_value(w.word, *def) * 0.017453292519943295;  // deg -> rad and back
            const auto word = a429::encode(*def, v / 0.017453292519943295, a429::sdi_of(w.word));
            bytes += out->encode({*word, 0, std::nullopt}, *reframe);
        }
    } sink;
    sink.def = def;
    sink.out = &out;
    sink.reframe = &reframe;
    for (auto _ : state) {
        in.feed(std::span(frame.data(), a429::CobsTimestampFramer::kFrameBytes), sink);
        benchmark::DoNotOptimize(reframe);
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CobsRepublishWord);

// ---- the harness ----

struct Options {
    std::string hilgate;
    std::string schedule = "bench/bridge_latency_schedule.toml";
    int channels = 8;
    double warmup_s = 2;
    double measure_s = 8;
    int runs = 3;
    int tick_us = 1000;  // the converter hands words over in batches this often (an FTDI latency timer)
    std::vector<bool> records{true, false};  // record modes, interleaved within each run index
    int web_clients = 0;  // > 0: console off and on (--web, this many /api/stream clients), interleaved, not recording
    std::string keep_dir;                    // keep the generated configuration and logs here
    int fifo_harness = 0, fifo_hilgate = 0;  // > 0: SCHED_FIFO at this priority (as chrt -f)
    bool baseline = false;  // a bare byte forwarder instead of hilgate: what the ptys and the machine cost
    std::string frame_path_cpus, worker_cpus;  // hilgate's [bench] thread placement (empty: any CPU)
    std::vector<int> harness_cpus;  // the harness and its peers (the rest of the bench) on these CPUs
    LoadPlan load;
};

struct CpuSample {
    double cpu_s = 0;
    std::int64_t t_ns = 0;
};

CpuSample cpu_of(pid_t pid) {
    std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
    std::string s((std::istreambuf_iterator<char>(f)), {});
    std::istringstream rest(s.substr(s.rfind(')') + 2));
    std::string field;
    unsigned long long utime = 0, stime = 0;
    for (int i = 3; i <= 15 && rest >> field; ++i) {
        if (i == 14) utime = std::stoull(field);
        if (i == 15) stime = std::stoull(field);
    }
    return {static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK)), now_ns()};
}

double vm_hwm_mib(pid_t pid) {  // peak resident set so far
    std::ifstream f("/proc/" + std::to_string(pid) + "/status");
    for (std::string line; std::getline(f, line);)
        if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
    return NAN;
}

std::string loadavg() {
    std::ifstream f("/proc/loadavg");
    std::string a, b, c;
    f >> a >> b >> c;
    return a + " " + b + " " + c;
}

std::string read_text(const std::string& path) {
    std::ifstream f(path);
    return {std::istreambuf_iterator<char>(f), {}};
}

std::string make_config(const std::vector<Channel>& channels, const Options& o, const std::string& dir) {
    std::ostringstream c;
    c << "[bench]\nname = \"latency\"\nspeed = 1\nduration_s = 0\nmodel_rate_hz = " << o.load.model_rate_hz
      << "\nrun_dir = \"" << dir << "/runs\"\ncontrol_socket = \"" << dir << "/control.sock\"\n";
    if (!o.frame_path_cpus.empty()) c << "frame_path_cpus = \"" << o.frame_path_cpus << "\"\n";
    if (!o.worker_cpus.empty()) c << "worker_cpus = \"" << o.worker_cpus << "\"\n";
    c << '\n';
    const char* sensors[][2] = {{"adc", "air_data"}, {"baro", "baro_altimeter"}, {"ra", "radio_altimeter"},
                                {"hdg", "heading"},  {"doppler", "doppler"},     {"gnss", "gnss"},
                                {"ins", "ins"}};
    for (const auto& s : sensors) c << "[[sensor]]\nname = \"" << s[0] << "\"\ntype = \"" << s[1] << "\"\n\n";
    c << a429_config(channels) << load_config(o.load);
    return c.str();
}

void set_fifo(int priority) {  // as chrt -f PRIORITY; 0: back to normal scheduling
    const sched_param sp{priority};
    if (sched_setscheduler(0, priority > 0 ? SCHED_FIFO : SCHED_OTHER, &sp) != 0)
        throw std::runtime_error("SCHED_FIFO: not permitted");
}

pid_t start_hilgate(const Options& o, const std::string& dir, bool record, bool web) {
    const pid_t pid = fork();
    if (pid == 0) {
        const int out = ::open((dir + "/hilgate.out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int err = ::open((dir + "/hilgate.err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(out, 1);
        dup2(err, 2);
        const sched_param sp{o.fifo_hilgate};
        sched_setscheduler(0, o.fifo_hilgate > 0 ? SCHED_FIFO : SCHED_OTHER, &sp);
        if (!o.harness_cpus.empty()) {  // off the harness's CPUs: hilgate places its own threads
            cpu_set_t all;
            CPU_ZERO(&all);
            for (int c = 0; c < CPU_SETSIZE; ++c) CPU_SET(c, &all);
            sched_setaffinity(0, sizeof all, &all);
        }
        // The harness stops it with SIGINT; the duration is only a backstop (the summary would then say so).
        const double backstop_s = o.warmup_s + o.measure_s + 60;
        std::vector<std::string> args{o.hilgate,     "run",        dir + "/latency.toml",
                                      "--no-status", "--duration", std::to_string(backstop_s)};
        if (record)
            args.insert(args.end(), {"--record", dir + "/runs/latency.db"});
        else
            args.push_back("--no-record");
        if (web) args.insert(args.end(), {"--web", "127.0.0.1:0"});
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        execv(argv[0], argv.data());
        _exit(127);
    }
    return pid;
}

bool wait_running(pid_t pid, const std::string& dir) {
    for (int i = 0; i < 200; ++i) {
        if (read_text(dir + "/hilgate.err").find("running") != std::string::npos) return true;
        int status = 0;
        if (waitpid(pid, &status, WNOHANG) == pid) return false;
        usleep(50'000);
    }
    return false;
}

// The control experiment: in-slave -> out-slave byte copy, one epoll loop, for as long as hilgate would run.
pid_t start_forwarder(const std::vector<Channel>& channels, const Options& o) {
    const pid_t pid = fork();
    if (pid != 0) return pid;
    const int ep = epoll_create1(0);
    for (std::size_t k = 0; k < channels.size(); ++k) {
        epoll_event ev{EPOLLIN, {.u64 = k}};
        epoll_ctl(ep, EPOLL_CTL_ADD, channels[k].in_slave, &ev);
    }
    std::array<char, 4096> buf;
    std::array<epoll_event, 16> events;
    const std::int64_t end = now_ns() + static_cast<std::int64_t>((o.warmup_s + o.measure_s + 1) * 1e9);
    while (now_ns() < end) {
        const int n = epoll_wait(ep, events.data(), static_cast<int>(events.size()), 100);
        for (int i = 0; i < n; ++i) {
            const Channel& ch = channels[events[i].data.u64];
            const ssize_t got = ::read(ch.in_slave, buf.data(), buf.size());
            if (got > 0 && ::write(ch.out_slave, buf.data(), static_cast<std::size_t>(got)) != got) _exit(3);
        }
    }
    _exit(0);
}

// Waits for the process to end; returns its exit code (128 + N when signal N ended it).
int wait_exit(pid_t pid) {
    int status = 0;
    for (int i = 0; i < 2400; ++i) {  // hilgate writes the record and the report on the way out
        if (waitpid(pid, &status, WNOHANG) == pid)
            return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        usleep(50'000);
    }
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    return 128 + SIGKILL;
}

RunResult summarise(std::vector<Channel>& channels, const CpuSample& c0, const CpuSample& c1) {
    RunResult r;
    std::vector<std::int64_t> lat;
    for (const auto& ch : channels) {
        match(ch.sent, ch.received, ch.measure_first, ch.measure_end, c0.t_ns, c1.t_ns, lat, r);
        r.stalls += ch.stalls;
        r.bad_frames += ch.reader.counters().framing_errors + ch.reader.counters().overruns;
    }
    const double wall_s = static_cast<double>(c1.t_ns - c0.t_ns) * 1e-9;
    r.cpu_pct = 100.0 * (c1.cpu_s - c0.cpu_s) / wall_s;
    r.words_per_s = static_cast<double>(r.sent) / wall_s;
    r.p50_us = percentile(lat, 0.50);
    r.p99_us = percentile(lat, 0.99);
    r.p999_us = percentile(lat, 0.999);
    r.max_us = lat.empty() ? NAN : static_cast<double>(*std::max_element(lat.begin(), lat.end())) * 1e-3;
    return r;
}

// Plays the schedule on every channel for warmup + measure seconds; returns hilgate's CPU at the window's
// ends.
std::pair<CpuSample, CpuSample> play(std::vector<Channel>& channels, const Options& o, pid_t pid,
                                     std::int64_t start) {
    const std::int64_t tick = std::int64_t{o.tick_us} * 1000;
    std::int64_t next = start;
    bool measuring = false;
    CpuSample c0;
    for (;;) {
        next += tick;
        const timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
        const double t_s = static_cast<double>(now_ns() - start) * 1e-9;
        if (t_s >= o.warmup_s + o.measure_s) break;
        if (!measuring && t_s >= o.warmup_s) {
            measuring = true;
            for (auto& ch : channels) ch.measure_first = ch.sent.size();
            c0 = cpu_of(pid);
        }
        for (auto& ch : channels) {
            schedule_words(ch, t_s);
            flush(ch);
        }
    }
    const CpuSample c1 = cpu_of(pid);
    for (auto& ch : channels) ch.measure_end = ch.sent.size();
    for (int i = 0; i < 1000; ++i) {  // the converters' FIFOs drain (counted as stalls when they had to)
        bool left = false;
        for (auto& ch : channels) flush(ch), left = left || !ch.pending.empty();
        if (!left) break;
        usleep(1000);
    }
    return {c0, c1};
}

// The load's counters over (about) the measured window, from the control socket: the first request is
// served half a second before the window opens, so its cost in hilgate's loop falls outside it.
struct LoadWindow {
    BusCounters start, end;
    std::int64_t t_start = 0, t_end = 0;
};

void sample_counters(const std::string& socket, BusCounters& into, std::int64_t& t) {
    const std::int64_t before = now_ns();
    const auto reply = control_request(socket, "status");
    t = (before + now_ns()) / 2;
    if (reply) into = parse_status_json(*reply);
}

void write_lost(const std::string& dir, const RunResult& r, std::int64_t t0_ns) {
    std::ofstream lost(dir + "/lost.txt");
    for (const auto& w : r.lost_words)
        lost << std::hex << w.word << std::dec << " label " << octal(a429::label_of(w.word)) << " sdi "
             << a429::sdi_of(w.word) << " at " << static_cast<double>(w.t_ns - t0_ns) * 1e-9 << " s\n";
    for (const auto t : r.lost_twins) lost << "twin " << t << "\n";
    for (const auto& w : r.unexpected_words)
        lost << "unexpected " << std::hex << w.word << std::dec << " label " << octal(a429::label_of(w.word))
             << " sdi " << a429::sdi_of(w.word) << " ssm " << ((w.word >> 29) & 3) << " at "
             << static_cast<double>(w.t_ns - t0_ns) * 1e-9 << " s\n";
}

// hilgate's side of a run: its exit code, that its summary was printed after the SIGINT, the load's counters.
void check_hilgate_output(const std::string& dir, const LoadPlan& plan, const LoadWindow& w, RunResult& r) {
    const std::string out = read_text(dir + "/hilgate.out");
    r.summary_printed = out.find("VERDICT: ") != std::string::npos;
    r.stopped_by_signal = out.find("(stopped by signal") != std::string::npos;
    r.load = summarise_load(plan, w.start, w.end, static_cast<double>(w.t_end - w.t_start) * 1e-9,
                            parse_status_table(out));
    parse_record_line(out, r.load);
    if (r.exit_code != 0 || !r.summary_printed || !r.stopped_by_signal)
        std::fprintf(stderr, "hilgate exited %d, summary %s, %s: see %s/hilgate.{out,err}\n", r.exit_code,
                     r.summary_printed ? "printed" : "MISSING",
                     r.stopped_by_signal ? "stopped by SIGINT" : "NOT stopped by the SIGINT", dir.c_str());
}

// The console's stream clients, as browsers would be: each reads /api/stream until stopped.
struct WebClients {
    std::atomic<bool> stop{false};
    std::atomic<std::uint64_t> bytes{0};
    std::vector<std::thread> readers;
    void start(int port, int n) {
        for (int i = 0; i < n; ++i)
            readers.emplace_back([this, port] {
                const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
                sockaddr_in a{};
                a.sin_family = AF_INET;
                a.sin_port = htons(static_cast<std::uint16_t>(port));
                a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
                const std::string request =
                    "GET /api/stream HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n\r\n";
                if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
                    ::write(fd, request.data(), request.size()) != static_cast<ssize_t>(request.size())) {
                    ::close(fd);
                    return;
                }
                char buffer[16384];
                while (!stop) {
                    pollfd p{fd, POLLIN, 0};
                    if (poll(&p, 1, 100) != 1) continue;
                    const ssize_t n = ::read(fd, buffer, sizeof buffer);
                    if (n <= 0) break;
                    bytes += static_cast<std::uint64_t>(n);
                }
                ::close(fd);
            });
    }
    void finish() {
        stop = true;
        for (auto& t : readers) t.join();
        readers.clear();
    }
};

// The port of "web console: http://127.0.0.1:PORT/?token=..." in hilgate's start-up lines.
int web_port(const std::string& dir) {
    const std::string err = read_text(dir + "/hilgate.err");
    const auto at = err.find("web console: http://127.0.0.1:");
    if (at == std::string::npos) throw std::runtime_error("no 'web console:' line: see " + dir + "/hilgate.err");
    return std::stoi(err.substr(at + std::strlen("web console: http://127.0.0.1:")));
}

std::string run_dir(const Options& o, int index, bool record) {
    std::string dir = o.keep_dir.empty() ? std::string("/tmp/hilgate-latency-XXXXXX") : o.keep_dir;
    if (o.keep_dir.empty() && !mkdtemp(dir.data())) throw std::runtime_error("mkdtemp failed");
    if (!o.keep_dir.empty()) dir += "/run" + std::to_string(index) + (record ? "-record" : "-norecord");
    std::filesystem::create_directories(dir + "/runs");
    return dir;
}

RunResult run_once(const Options& o, const std::vector<Stream>& schedule, int index, bool record, bool web) {
    const std::string dir = run_dir(o, index, record) + (web && !o.keep_dir.empty() ? "-web" : "");
    std::filesystem::create_directories(dir + "/runs");
    LoadPlan plan = o.load;
    Peers peers;
    if (!o.baseline) peers = start_modbus_peers(o.hilgate, plan, dir);
    auto channels =
        make_channels(o.channels, schedule, o.warmup_s + o.measure_s, 7u + static_cast<std::uint32_t>(index));
    Options with_ports = o;
    with_ports.load = plan;
    std::ofstream(dir + "/latency.toml") << make_config(channels, with_ports, dir);
    const std::string load_before = loadavg();
    std::atomic<bool> stop{false};
    std::thread receiver([&] { receive_loop(channels, stop); });  // from the start: nothing backs up
    const pid_t pid = o.baseline ? start_forwarder(channels, o) : start_hilgate(o, dir, record, web);
    if (!o.baseline && !wait_running(pid, dir)) {
        stop = true;
        receiver.join();
        stop_peers(peers);
        throw std::runtime_error("hilgate did not start: see " + dir + "/hilgate.err");
    }
    WebClients clients;
    if (web) clients.start(web_port(dir), o.web_clients);
    usleep(300'000);
    LoadWindow w;
    const std::string socket = dir + "/control.sock";
    const std::int64_t start = now_ns();
    std::thread sampler([&] {
        if (o.baseline) return;
        const std::int64_t at = start + static_cast<std::int64_t>((o.warmup_s - 0.5) * 1e9);
        const timespec ts{static_cast<time_t>(at / 1'000'000'000), static_cast<long>(at % 1'000'000'000)};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
        sample_counters(socket, w.start, w.t_start);
    });
    const auto [c0, c1] = play(channels, o, pid, start);
    sampler.join();
    const double rss_mib = vm_hwm_mib(pid);
    usleep(200'000);  // the last republished words come out
    if (!o.baseline) sample_counters(socket, w.end, w.t_end), kill(pid, SIGINT);
    const int exit_code = wait_exit(pid);  // read until it ends: its write-drop counter stays meaningful
    clients.finish();
    stop = true;
    receiver.join();
    stop_peers(peers);
    RunResult r = summarise(channels, c0, c1);
    r.exit_code = exit_code;
    r.rss_mib = rss_mib;
    r.record = record;
    r.web = web;
    r.web_bytes = clients.bytes;
    r.load_before = load_before;
    r.load_after = loadavg();
    if (!o.keep_dir.empty() && (r.lost || r.unexpected)) write_lost(dir, r, c0.t_ns);
    if (r.lost)
        std::printf("lost words were sent between %+.3f s and %+.3f s of the measured window\n",
                    static_cast<double>(r.first_lost_ns - c0.t_ns) * 1e-9,
                    static_cast<double>(r.last_lost_ns - c0.t_ns) * 1e-9);
    if (!o.baseline) check_hilgate_output(dir, plan, w, r);
    close_channels(channels);
    if (o.keep_dir.empty()) std::filesystem::remove_all(dir);
    return r;
}

void print(const char* what, const RunResult& r) {
    std::printf(
        "%-14s p50 %6.1f us  p99 %7.1f us  p99.9 %7.1f us  max %8.1f us  cpu %5.1f %%  rss %.1f MiB  in %.0f "
        "words/s  lost %llu of %llu  extra %llu (+%llu outside the window)  bad frames %llu  stalls %llu  "
        "load %s "
        "-> "
        "%s\n",
        what, r.p50_us, r.p99_us, r.p999_us, r.max_us, r.cpu_pct, r.rss_mib, r.words_per_s,
        static_cast<unsigned long long>(r.lost), static_cast<unsigned long long>(r.sent),
        static_cast<unsigned long long>(r.unexpected), static_cast<unsigned long long>(r.unexpected_outside),
        static_cast<unsigned long long>(r.bad_frames), static_cast<unsigned long long>(r.stalls),
        r.load_before.c_str(), r.load_after.c_str());
    std::fflush(stdout);
}

void print_load(const LoadPlan& plan, const RunResult& r) {
    const LoadResult& l = r.load;
    const auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
    std::printf(
        "%-14s CAN %d x %.0f frames/s planned: %.0f in / %.0f out per bus per s measured%s, run %llu "
        "emulated %llu in %llu out %llu read back, lost %llu (%llu in flight at the stop); Modbus %d x "
        "%.0f Hz: %.1f polls/s per device, %llu polls %llu values %llu failed; record %llu samples %llu "
        "dropped; ARINC-429 write drops %llu, input errors %llu; exit %d, summary %s\n",
        "", plan.can_buses, plan.can_rate_planned(), l.can_in_per_s, l.can_out_per_s,
        l.counters_seen ? "" : " (NO control-socket sample)", u(l.can_emulated), u(l.can_in), u(l.can_out),
        u(l.can_readback), u(l.can_lost), u(l.can_in_flight), plan.modbus_devices, plan.modbus_hz,
        l.modbus_polls_per_s, u(l.modbus_polls), u(l.modbus_values), u(l.modbus_failed), u(l.record_samples),
        u(l.record_dropped), u(l.a429_write_drops), u(l.a429_input_errors), r.exit_code,
        !r.summary_printed    ? "MISSING"
        : r.stopped_by_signal ? "printed after SIGINT"
                              : "printed, NO SIGINT");
    std::fflush(stdout);
}

// A run's mode: recording or not, the console serving clients or not.
struct Mode {
    bool record = false, web = false;
    const char* name;
};

std::vector<RunResult> of_mode(const std::vector<RunResult>& runs, const Mode& m) {
    std::vector<RunResult> out;
    for (const auto& r : runs)
        if (r.record == m.record && r.web == m.web) out.push_back(r);
    return out;
}

// The median of every figure over the runs, with the runs' range beside it; returns the median.
RunResult print_median(const char* what, std::vector<RunResult> runs) {
    RunResult m = runs[runs.size() / 2];
    m.p50_us = median_of(runs, &RunResult::p50_us);
    m.p99_us = median_of(runs, &RunResult::p99_us);
    m.p999_us = median_of(runs, &RunResult::p999_us);
    m.max_us = median_of(runs, &RunResult::max_us);
    m.cpu_pct = median_of(runs, &RunResult::cpu_pct);
    m.words_per_s = median_of(runs, &RunResult::words_per_s);
    m.load_before = runs.front().load_before;
    m.load_after = runs.back().load_after;
    print(what, m);
    const auto range = [&](double RunResult::*f) {
        const auto [lo, hi] = std::minmax_element(
            runs.begin(), runs.end(), [&](const RunResult& a, const RunResult& b) { return a.*f < b.*f; });
        return std::pair{(*lo).*f, (*hi).*f};
    };
    const auto [p50a, p50b] = range(&RunResult::p50_us);
    const auto [p99a, p99b] = range(&RunResult::p99_us);
    const auto [maxa, maxb] = range(&RunResult::max_us);
    const auto [cpua, cpub] = range(&RunResult::cpu_pct);
    std::printf(
        "%-14s p50 %.1f-%.1f us, p99 %.1f-%.1f us, max %.0f-%.0f us, cpu %.1f-%.1f %% over %zu runs\n",
        "  range", p50a, p50b, p99a, p99b, maxa, maxb, cpua, cpub, runs.size());
    return m;
}

Options parse_options(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto value = [&] {
            if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
            return std::string(argv[++i]);
        };
        if (a == "--harness")
            continue;
        else if (a == "--hilgate")
            o.hilgate = value();
        else if (a == "--schedule")
            o.schedule = value();
        else if (a == "--channels")
            o.channels = std::stoi(value());
        else if (a == "--warmup")
            o.warmup_s = std::stod(value());
        else if (a == "--seconds")
            o.measure_s = std::stod(value());
        else if (a == "--runs")
            o.runs = std::stoi(value());
        else if (a == "--tick-us")
            o.tick_us = std::stoi(value());
        else if (a == "--no-record")
            o.records = {false};
        else if (a == "--web-clients")
            o.web_clients = std::stoi(value());
        else if (a == "--record") {
            const std::string v = value();
            if (v != "on" && v != "off" && v != "both") throw std::runtime_error("--record on|off|both");
            o.records = v == "both" ? std::vector<bool>{true, false} : std::vector<bool>{v == "on"};
        } else if (a == "--keep")
            o.keep_dir = value();
        else if (a == "--fifo")
            o.fifo_harness = o.fifo_hilgate = std::stoi(value());
        else if (a == "--fifo-harness")
            o.fifo_harness = std::stoi(value());
        else if (a == "--fifo-hilgate")
            o.fifo_hilgate = std::stoi(value());
        else if (a == "--cpus") {  // FRAME:WORKERS[:HARNESS], CPU lists: hilgate's placement, then the harness's
            std::string v = value();
            const auto colon = v.find(':');
            if (colon == std::string::npos) throw std::runtime_error("--cpus FRAME_PATH:WORKERS[:HARNESS], e.g. 0:1:1");
            o.frame_path_cpus = v.substr(0, colon), v = v.substr(colon + 1);
            const auto second = v.find(':');
            o.worker_cpus = v.substr(0, second);
            if (second != std::string::npos) {
                auto h = hilgate::sched::parse_cpu_list(v.substr(second + 1));
                if (!h) throw std::runtime_error("--cpus: harness CPUs: " + h.error());
                o.harness_cpus = *h;
            }
        } else if (a == "--baseline")
            o.baseline = true;
        else if (a == "--can-buses")
            o.load.can_buses = std::stoi(value());
        else if (a == "--can-rate")
            o.load.can_rate = std::stod(value());
        else if (a == "--model-rate")
            o.load.model_rate_hz = std::stod(value());
        else if (a == "--modbus-devices")
            o.load.modbus_devices = std::stoi(value());
        else if (a == "--modbus-hz")
            o.load.modbus_hz = std::stod(value());
        else if (a == "--stimuli")
            o.load.stimulus_devices = std::stoi(value());
        else if (a == "--stimulus-hz")
            o.load.stimulus_hz = std::stod(value());
        else if (a == "--no-load")
            o.load.can_buses = 0, o.load.modbus_devices = 0;
        else
            throw std::runtime_error("unknown option " + a);
    }
    if (o.hilgate.empty() && !o.baseline) throw std::runtime_error("--hilgate PATH is required");
    if (o.warmup_s < 1)
        throw std::runtime_error("--warmup is at least 1 s (the load's counters are read before the window)");
    if (o.baseline) o.records = {false}, o.load.can_buses = 0, o.load.modbus_devices = 0, o.load.stimulus_devices = 0;
    return o;
}

void print_plan(const Options& o, const std::vector<Stream>& schedule) {
    const double rate = words_per_s(schedule);
    std::printf(
        "%d channels x %zu label streams, %.1f words/s each (%.1f %% of 100 kbit/s), %d us ticks, %s, record "
        "%s, "
        "harness %s, hilgate %s, %d runs of %.0f s\n",
        o.channels, schedule.size(), rate, 100.0 * rate / (100e3 / 36.0), o.tick_us,
        o.baseline ? "BASELINE (byte forwarder, no hilgate)" : "hilgate",
        o.web_clients > 0 && !o.baseline ? "off, the web console off and on (interleaved)"
        : o.records.size() == 2          ? "on and off (interleaved)"
        : o.records[0]                   ? "on"
                                         : "off",
        o.fifo_harness > 0 ? "SCHED_FIFO" : "SCHED_OTHER", o.fifo_hilgate > 0 ? "SCHED_FIFO" : "SCHED_OTHER",
        o.runs, o.measure_s);
    if (o.baseline) return;
    if (!o.frame_path_cpus.empty() || !o.worker_cpus.empty())
        std::printf("hilgate threads: frame path on CPUs %s, workers on CPUs %s; harness on CPUs %s\n",
                    o.frame_path_cpus.empty() ? "any" : o.frame_path_cpus.c_str(),
                    o.worker_cpus.empty() ? "any" : o.worker_cpus.c_str(),
                    o.harness_cpus.empty() ? "any" : hilgate::sched::to_cpu_list(o.harness_cpus).c_str());
    std::printf(
        "load: %d CAN buses (loopback) x %d emulated parameters at %.0f Hz model ticks = %.0f frames/s each, "
        "republished on %d readback buses; %d Modbus TCP devices (hilgate emulate modbus) polled at %.0f "
        "Hz\n",
        o.load.can_buses, o.load.can_parameters_per_bus(), o.load.model_rate_hz, o.load.can_rate_planned(),
        o.load.can_buses, o.load.modbus_devices, o.load.modbus_hz);
}

int harness(int argc, char** argv) {
    const Options o = parse_options(argc, argv);
    const auto schedule = load_schedule(o.schedule);
    if (o.fifo_harness > 0) set_fifo(o.fifo_harness);  // inherited by the harness's threads
    if (!o.harness_cpus.empty()) {  // inherited by the harness's threads and the peers it starts
        cpu_set_t set;
        CPU_ZERO(&set);
        for (int c : o.harness_cpus) CPU_SET(c, &set);
        if (sched_setaffinity(0, sizeof set, &set) != 0) throw std::runtime_error("--cpus: harness CPUs refused");
    }
    print_plan(o, schedule);
    std::vector<Mode> modes;
    if (o.web_clients > 0 && !o.baseline)
        modes = {{false, true, "web"}, {false, false, "no-web"}};
    else
        for (const bool record : o.records) modes.push_back({record, false, o.baseline ? "" : record ? "record" : "no-rec"});
    std::vector<RunResult> runs;
    for (int i = 0; i < o.runs; ++i)
        for (const Mode& mode : modes) {
            runs.push_back(run_once(o, schedule, i, mode.record, mode.web));
            const std::string what = "run " + std::to_string(i + 1) + (*mode.name ? " " : "") + mode.name;
            print(what.c_str(), runs.back());
            if (!o.baseline) print_load(o.load, runs.back());
            if (mode.web)
                std::printf("%-14s web console: %d stream clients read %.1f KiB\n", "", o.web_clients,
                            static_cast<double>(runs.back().web_bytes) / 1024);
        }
    bool met = true;
    std::vector<double> p99s;
    for (const Mode& mode_ : modes) {
        const auto mode = of_mode(runs, mode_);
        const RunResult m = print_median((std::string("median") + (*mode_.name ? " " : "") + mode_.name).c_str(), mode);
        std::uint64_t lost = 0;
        bool clean = true;
        for (const auto& r : mode) {
            lost += r.lost + load_lost(r.load);  // extra words are not loss: see match()
            clean = clean && (o.baseline || (r.exit_code == 0 && r.summary_printed && r.stopped_by_signal));
        }
        met = met && m.p99_us <= 200 && m.cpu_pct < 15 && lost == 0 && clean;
        p99s.push_back(m.p99_us);
    }
    if (p99s.size() == 2 && o.web_clients > 0)
        std::printf("the console with %d clients changes p99 by %+.1f %% (median %.1f us vs %.1f us off; compare the "
                    "ranges)\n",
                    o.web_clients, 100.0 * (p99s[0] / p99s[1] - 1), p99s[0], p99s[1]);
    else if (p99s.size() == 2)
        std::printf(
            "recording raises p99 by %+.1f %% (median %.1f us recording vs %.1f us not; issue 8: <= +10 "
            "%%)\n",
            100.0 * (p99s[0] / p99s[1] - 1), p99s[0], p99s[1]);
    std::printf("targets (p99 <= 200 us, cpu < 15 %% of one core, zero loss, clean SIGINT stop): %s\n",
                met ? "met" : "NOT met");
    return met ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
    for (int i = 1; i < argc; ++i)
        if (std::strcmp(argv[i], "--harness") == 0) {
            try {
                return harness(argc, argv);
            } catch (const std::exception& e) {
                std::fprintf(stderr, "bench_bridge_latency: %s\n", e.what());
                return 2;
            }
        }
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
