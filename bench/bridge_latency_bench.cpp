// Two programs in one. Without --harness: Google Benchmark of the protocol work one republished ARINC-429
// word costs (COBS frame in -> word -> engineering value -> word -> COBS frame out), no engine.
// With --harness --hilgate PATH: the end-to-end latency harness of the bridge. It creates 2 x N ptys, writes
// a `hilgate run` configuration whose buses are those ptys (`port = /dev/pts/K`, not emulated), plays N
// ARINC-429 converters (COBS framing) at the full high-speed bus rate from a real label schedule, reads the
// republished words back, matches them (channel + whole word, per label stream in order) and prints
// latency p50 / p99 / max (pty write -> pty read), hilgate's CPU (utime + stime from /proc over the measured
// window) and loss (words in the measured window never seen out). Runs hilgate --runs times; prints the
// median. See bench/bridge_latency_schedule.toml for the schedule.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <pty.h>
#include <sched.h>
#include <signal.h>
#include <sys/epoll.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <toml++/toml.h>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/bridge_latency_match.hpp"
#include "drivers/arinc429/codec.hpp"
#include "drivers/arinc429/framer_cobs.hpp"
#include "drivers/arinc429/label_db.hpp"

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

std::int64_t now_ns() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

struct Options {
    std::string hilgate;
    std::string schedule = "bench/bridge_latency_schedule.toml";
    int channels = 8;
    double warmup_s = 2;
    double measure_s = 20;
    int runs = 3;
    int tick_us = 1000;     // the converter hands words over in batches this often (an FTDI latency timer)
    bool record = true;     // hilgate records every run by default
    std::string keep_dir;   // keep the generated configuration and logs here
    int fifo = 0;           // > 0: SCHED_FIFO at this priority for the harness and hilgate (as chrt -f)
    bool baseline = false;  // a bare byte forwarder instead of hilgate: what the ptys and the machine cost
};

struct Stream {
    const a429::LabelDef* def;
    unsigned sdi;
    double period_s;
    double next_s;
    std::uint32_t counter = 0;
    std::uint32_t modulo;  // distinct values the label carries: each word of a stream is unique for a while
};

struct Channel {
    int in_master = -1, in_slave = -1, out_master = -1, out_slave = -1;
    std::string in_path, out_path;
    std::vector<Stream> streams;
    std::vector<std::byte> pending;  // frames the pty had no room for yet (the converter's FIFO)
    std::size_t pending_off = 0;
    std::vector<Stamp> sent;  // t_ns filled when the frame's last byte was written
    std::size_t stamped = 0;
    std::uint64_t bytes_written = 0;
    std::uint64_t measure_first = 0, measure_end = 0;  // sent[] indices of the measured window
    std::vector<Stamp> received;
    a429::CobsTimestampFramer writer, reader;  // the sender's and the receiver's, one per thread
    std::uint64_t stalls = 0;
};

std::vector<Stream> load_schedule(const std::string& path) {
    const auto doc = toml::parse_file(path);
    const auto& db = a429::LabelDb::builtin();
    std::vector<Stream> out;
    for (const auto& node : *doc["stream"].as_array()) {
        const auto& t = *node.as_table();
        const std::string equipment = t["equipment"].value_or(std::string{});
        const double period_s = t["period_ms"].value_or(0.0) / 1000.0;
        std::vector<unsigned> sdis;
        if (const auto* list = t["sdi"].as_array())
            for (const auto& s : *list) sdis.push_back(static_cast<unsigned>(s.value_or(0)));
        for (const auto& l : *t["labels"].as_array()) {
            const auto label = a429::parse_label(l.value_or(std::string{}));
            const a429::LabelDef* def = label ? db.find(*label, equipment) : nullptr;
            if (!def || period_s <= 0)
                throw std::runtime_error(path + ": bad stream " + l.value_or(std::string{}));
            const double steps = std::floor(def->max_value() / def->resolution());
            const auto modulo = static_cast<std::uint32_t>(std::min(steps, 65536.0));
            if (sdis.empty()) out.push_back({def, 0, period_s, 0, 0, modulo});
            for (unsigned s : sdis) out.push_back({def, s, period_s, 0, 0, modulo});
        }
    }
    return out;
}

std::string octal(std::uint8_t label) {
    char b[4];
    std::snprintf(b, sizeof b, "%03o", label);
    return b;
}

// One [[parameter]] per stream: read on in-K, checked against a model output, republished as is on out-K.
std::string make_config(const std::vector<Channel>& channels, const std::string& dir) {
    static const char* kModels[] = {
        "adc.pressure_altitude_m",  "adc.cas_mps",   "baro.altitude_m", "ra.height_m", "hdg.heading_deg",
        "doppler.ground_speed_mps", "gnss.height_m", "ins.pitch_deg",   "ins.roll_deg"};
    std::ostringstream c;
    c << "[bench]\nname = \"latency\"\nspeed = 1\nduration_s = 0\nmodel_rate_hz = 100\nrun_dir = \"" << dir
      << "/runs\"\n\n";
    const char* sensors[][2] = {{"adc", "air_data"}, {"baro", "baro_altimeter"}, {"ra", "radio_altimeter"},
                                {"hdg", "heading"},  {"doppler", "doppler"},     {"gnss", "gnss"},
                                {"ins", "ins"}};
    for (const auto& s : sensors) c << "[[sensor]]\nname = \"" << s[0] << "\"\ntype = \"" << s[1] << "\"\n\n";
    for (std::size_t k = 0; k < channels.size(); ++k)
        for (const auto& [name, path] : {std::pair{"in", channels[k].in_path}, {"out", channels[k].out_path}})
            c << "[[bus]]\nname = \"" << name << k << "\"\nkind = \"a429\"\nport = \"" << path
              << "\"\nbaud = 460800\nframing = \"cobs\"\n\n";
    std::size_t n = 0;
    for (std::size_t k = 0; k < channels.size(); ++k) {
        for (const auto& s : channels[k].streams) {
            std::string where =
                "label = \"" + octal(s.def->label) + "\", equipment = \"" + s.def->equipment + "\"";
            if (s.def->has_sdi) where += ", sdi = " + std::to_string(s.sdi);
            c << "[[parameter]]\nname = \"c" << k << "_" << s.def->name << "_" << s.sdi << "\"\nmodel = \""
              << kModels[n++ % std::size(kModels)] << "\"\non_failed = \"pass\"\nremove_bias = false\n"
              << "source = { bus = \"in" << k << "\", " << where << " }\npublish = { bus = \"out" << k
              << "\", " << where << " }\n\n";
        }
    }
    return c.str();
}

void open_pty(int& master, int& slave, std::string& path) {
    char name[64];
    if (openpty(&master, &slave, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    termios t{};
    tcgetattr(slave, &t);
    cfmakeraw(&t);
    tcsetattr(slave, TCSANOW, &t);
    fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
    path = name;
}

// Words due on this channel by `t_s`, framed into its pending buffer (one write per channel per tick).
void schedule_words(Channel& ch, double t_s) {
    for (auto& s : ch.streams) {
        while (s.next_s <= t_s) {
            s.next_s += s.period_s;
            const double value = static_cast<double>(s.counter++ % s.modulo) * s.def->resolution();
            const auto word = a429::encode(*s.def, value, s.sdi);
            if (!word) throw std::runtime_error("cannot encode " + s.def->name);
            std::array<std::byte, a429::CobsTimestampFramer::kFrameBytes> f{};
            const auto us = static_cast<std::uint32_t>(t_s * 1e6) & 0x7FFFFFFFu;
            ch.writer.encode({*word, 0, us}, f);
            ch.pending.insert(ch.pending.end(), f.begin(), f.end());
            ch.sent.push_back({*word, 0});
        }
    }
}

void flush(Channel& ch) {
    if (ch.pending_off == ch.pending.size()) return;
    // Stamped before the write: the reader may see the bytes before write() returns to us (a preemption).
    const std::int64_t t = now_ns();
    const ssize_t n =
        ::write(ch.in_master, ch.pending.data() + ch.pending_off, ch.pending.size() - ch.pending_off);
    if (n <= 0) {
        ++ch.stalls;
        return;
    }
    if (static_cast<std::size_t>(n) < ch.pending.size() - ch.pending_off) ++ch.stalls;
    ch.pending_off += static_cast<std::size_t>(n);
    ch.bytes_written += static_cast<std::uint64_t>(n);
    const std::size_t complete = ch.bytes_written / a429::CobsTimestampFramer::kFrameBytes;
    for (; ch.stamped < complete; ++ch.stamped) ch.sent[ch.stamped].t_ns = t;
    if (ch.pending_off == ch.pending.size()) ch.pending.clear(), ch.pending_off = 0;
}

struct ReceiveSink final : a429::WordSink {
    std::vector<Stamp>* out;
    std::int64_t t_ns = 0;
    void on_word(const a429::ReceivedWord& w) override { out->push_back({w.word, t_ns}); }
};

void receive_loop(std::vector<Channel>& channels, std::atomic<bool>& stop) {
    const int ep = epoll_create1(EPOLL_CLOEXEC);
    for (std::size_t k = 0; k < channels.size(); ++k) {
        epoll_event ev{EPOLLIN, {.u64 = k}};
        epoll_ctl(ep, EPOLL_CTL_ADD, channels[k].out_master, &ev);
    }
    std::array<std::byte, 65536> buf;
    std::array<epoll_event, 16> events;
    ReceiveSink sink;
    while (!stop.load(std::memory_order_relaxed)) {
        const int n = epoll_wait(ep, events.data(), static_cast<int>(events.size()), 50);
        for (int i = 0; i < n; ++i) {
            Channel& ch = channels[events[i].data.u64];
            const ssize_t got = ::read(ch.out_master, buf.data(), buf.size());
            if (got <= 0) continue;
            sink.t_ns = now_ns();
            sink.out = &ch.received;
            ch.reader.feed(std::span(buf.data(), static_cast<std::size_t>(got)), sink);
        }
    }
    close(ep);
}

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

pid_t start_hilgate(const Options& o, const std::string& dir) {
    const pid_t pid = fork();
    if (pid == 0) {
        const int out = ::open((dir + "/hilgate.out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int err = ::open((dir + "/hilgate.err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(out, 1);
        dup2(err, 2);
        // It ends by itself after the run (SIGINT would kill it: see the report), so its summary is kept.
        const double duration_s = o.warmup_s + o.measure_s + 3;
        std::vector<std::string> args{o.hilgate,     "run",        dir + "/latency.toml",
                                      "--no-status", "--duration", std::to_string(duration_s)};
        if (o.record)
            args.insert(args.end(), {"--record", dir + "/runs/latency.db"});
        else
            args.push_back("--no-record");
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
        std::ifstream f(dir + "/hilgate.err");
        std::string s((std::istreambuf_iterator<char>(f)), {});
        if (s.find("running") != std::string::npos) return true;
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
    const std::int64_t end = now_ns() + static_cast<std::int64_t>((o.warmup_s + o.measure_s + 3) * 1e9);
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

// Waits for hilgate to end its run; returns its exit code (128 + N when signal N ended it).
int wait_hilgate(pid_t pid) {
    int status = 0;
    for (int i = 0; i < 2400; ++i) {  // it writes the record and the report on the way out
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
        match(ch.sent, ch.received, ch.measure_first, ch.measure_end, lat, r);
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
std::pair<CpuSample, CpuSample> play(std::vector<Channel>& channels, const Options& o, pid_t pid) {
    const std::int64_t start = now_ns(), tick = std::int64_t{o.tick_us} * 1000;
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

std::vector<Channel> make_channels(const Options& o, const std::vector<Stream>& schedule,
                                   std::uint32_t seed) {
    std::vector<Channel> channels(static_cast<std::size_t>(o.channels));
    std::mt19937 rng(seed);
    double rate = 0;
    for (const auto& s : schedule) rate += 1.0 / s.period_s;
    const auto capacity = static_cast<std::size_t>(rate * (o.warmup_s + o.measure_s + 1) * 1.1);
    for (auto& ch : channels) {
        open_pty(ch.in_master, ch.in_slave, ch.in_path);
        open_pty(ch.out_master, ch.out_slave, ch.out_path);
        ch.streams = schedule;
        for (auto& s : ch.streams) s.next_s = std::uniform_real_distribution<double>(0, s.period_s)(rng);
        ch.sent.reserve(capacity);
        ch.received.reserve(capacity);
        ch.pending.reserve(65536);
    }
    return channels;
}

RunResult run_once(const Options& o, const std::vector<Stream>& schedule, int index) {
    std::string dir = o.keep_dir.empty() ? std::string("/tmp/hilgate-latency-XXXXXX") : o.keep_dir;
    if (o.keep_dir.empty() && !mkdtemp(dir.data())) throw std::runtime_error("mkdtemp failed");
    if (!o.keep_dir.empty()) dir += "/run" + std::to_string(index);
    std::filesystem::create_directories(dir + "/runs");
    auto channels = make_channels(o, schedule, 7u + static_cast<std::uint32_t>(index));
    std::ofstream(dir + "/latency.toml") << make_config(channels, dir);
    const std::string load_before = loadavg();
    std::atomic<bool> stop{false};
    std::thread receiver([&] { receive_loop(channels, stop); });  // from the start: nothing backs up
    const pid_t pid = o.baseline ? start_forwarder(channels, o) : start_hilgate(o, dir);
    if (!o.baseline && !wait_running(pid, dir)) {
        stop = true;
        receiver.join();
        throw std::runtime_error("hilgate did not start: see " + dir + "/hilgate.err");
    }
    usleep(300'000);
    const auto [c0, c1] = play(channels, o, pid);
    const double rss_mib = vm_hwm_mib(pid);
    const int exit_code = wait_hilgate(pid);  // read until it ends: its write-drop counter stays meaningful
    stop = true;
    receiver.join();
    RunResult r = summarise(channels, c0, c1);
    if (!o.keep_dir.empty() && r.lost) {
        std::ofstream lost(dir + "/lost.txt");
        for (const auto& w : r.lost_words)
            lost << std::hex << w.word << std::dec << " label " << octal(a429::label_of(w.word)) << " sdi "
                 << a429::sdi_of(w.word) << " at " << static_cast<double>(w.t_ns - c0.t_ns) * 1e-9 << " s\n";
        for (const auto t : r.lost_twins) lost << "twin " << t << "\n";
    }
    if (r.lost)
        std::printf("lost words were sent between %+.3f s and %+.3f s of the measured window\n",
                    static_cast<double>(r.first_lost_ns - c0.t_ns) * 1e-9,
                    static_cast<double>(r.last_lost_ns - c0.t_ns) * 1e-9);
    r.exit_code = exit_code;
    r.rss_mib = rss_mib;
    if (exit_code != 0)
        std::fprintf(stderr, "hilgate exited %d: see %s/hilgate.err\n", exit_code, dir.c_str());
    r.load_before = load_before;
    r.load_after = loadavg();
    for (auto& ch : channels)
        close(ch.in_master), close(ch.in_slave), close(ch.out_master), close(ch.out_slave);
    if (o.keep_dir.empty()) std::filesystem::remove_all(dir);
    return r;
}

void print(const char* what, const RunResult& r) {
    std::printf(
        "%-7s p50 %7.1f us  p99 %7.1f us  p99.9 %7.1f us  max %8.1f us  cpu %5.1f %%  rss %.1f MiB  in %.0f "
        "words/s  "
        "lost %llu of %llu  unexpected %llu  bad frames %llu  stalls %llu  load %s -> %s\n",
        what, r.p50_us, r.p99_us, r.p999_us, r.max_us, r.cpu_pct, r.rss_mib, r.words_per_s,
        static_cast<unsigned long long>(r.lost), static_cast<unsigned long long>(r.sent),
        static_cast<unsigned long long>(r.unexpected), static_cast<unsigned long long>(r.bad_frames),
        static_cast<unsigned long long>(r.stalls), r.load_before.c_str(), r.load_after.c_str());
    std::fflush(stdout);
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
            o.record = false;
        else if (a == "--keep")
            o.keep_dir = value();
        else if (a == "--fifo")
            o.fifo = std::stoi(value());
        else if (a == "--baseline")
            o.baseline = true;
        else
            throw std::runtime_error("unknown option " + a);
    }
    if (o.hilgate.empty() && !o.baseline) throw std::runtime_error("--hilgate PATH is required");
    return o;
}

int harness(int argc, char** argv) {
    const Options o = parse_options(argc, argv);
    const auto schedule = load_schedule(o.schedule);
    if (o.fifo > 0) {  // inherited by the harness's threads and by hilgate
        const sched_param sp{o.fifo};
        if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
            throw std::runtime_error("SCHED_FIFO: not permitted");
    }
    double rate = 0;
    for (const auto& s : schedule) rate += 1.0 / s.period_s;
    std::printf(
        "%d channels x %zu label streams, %.1f words/s each (%.1f %% of 100 kbit/s), %d us ticks, "
        "%s, record %s, %s, %d runs of %.0f s\n",
        o.channels, schedule.size(), rate, 100.0 * rate / (100e3 / 36.0), o.tick_us,
        o.baseline ? "BASELINE (byte forwarder, no hilgate)" : "hilgate", o.record ? "on" : "off",
        o.fifo > 0 ? "SCHED_FIFO" : "SCHED_OTHER", o.runs, o.measure_s);
    std::vector<RunResult> runs;
    for (int i = 0; i < o.runs; ++i) {
        runs.push_back(run_once(o, schedule, i));
        print(("run " + std::to_string(i + 1)).c_str(), runs.back());
    }
    RunResult m = runs[runs.size() / 2];
    m.p50_us = median_of(runs, &RunResult::p50_us);
    m.p99_us = median_of(runs, &RunResult::p99_us);
    m.p999_us = median_of(runs, &RunResult::p999_us);
    m.max_us = median_of(runs, &RunResult::max_us);
    m.cpu_pct = median_of(runs, &RunResult::cpu_pct);
    m.words_per_s = median_of(runs, &RunResult::words_per_s);
    m.load_before = runs.front().load_before;
    m.load_after = runs.back().load_after;
    print("median", m);
    std::uint64_t lost = 0;
    for (const auto& r : runs) lost += r.lost + r.unexpected;
    const bool met = m.p99_us <= 200 && m.cpu_pct < 15 && lost == 0;
    std::printf("targets (p99 <= 200 us, cpu < 15 %% of one core, zero loss): %s\n", met ? "met" : "NOT met");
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
