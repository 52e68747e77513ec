// 16 virtual converters on real kernel ptys, each streaming COBS records at the word rate of a 921,600-baud
// link (92,160 bytes/s / 10 bytes per record = 9,216 words/s). A forked writer paces the masters; this process
// reads the slaves through hilgate's termios backend with epoll, decodes, converts to engineering units and
// checks every sequence number (carried in the timestamp field) and value. CPU is this process's getrusage
// over the run, so the writer is not counted. Run time: HILGATE_PTY_BENCH_S seconds (default 5).
#include <benchmark/benchmark.h>
#include <pty.h>
#include <sys/epoll.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "drivers/arinc429/codec.hpp"
#include "drivers/arinc429/framer.hpp"
#include "drivers/serial/open.hpp"

namespace {

using namespace hilgate;
constexpr int kPorts = 16;
constexpr double kWordsPerSecond = 921600.0 / 10 / 10;  // 8N1 = 10 bits per byte, 10 bytes per record

struct Expected {
    std::vector<a429::Word> words;  // one per label in rotation
    std::vector<double> values;
    a429::LabelDb::View view = a429::LabelDb::builtin().view("irs");
    Expected() {
        for (const auto* def : view)
            if (def && def->encoding == a429::Encoding::bnr && def->has_sdi) {
                const double v = std::round(def->max_value() / 3 / def->resolution()) * def->resolution();
                words.push_back(*a429::encode(*def, v));
                values.push_back(v);
            }
    }
};

double now_s() {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

// The writer: every millisecond, top each port up to rate x elapsed words.
[[noreturn]] void writer(const std::array<int, kPorts>& masters, double seconds, const Expected& e) {
    const auto framer = std::move(*a429::make_framer("cobs"));
    const auto total = static_cast<std::uint64_t>(seconds * kWordsPerSecond);
    std::array<std::uint64_t, kPorts> sent{};
    std::vector<std::byte> buf(64 * 1024);
    const double start = now_s();
    for (bool done = false; !done;) {
        const auto due = std::min<std::uint64_t>(total, static_cast<std::uint64_t>((now_s() - start) * kWordsPerSecond));
        done = true;
        for (int p = 0; p < kPorts; ++p) {
            std::size_t n = 0;
            for (std::uint64_t s = sent[p]; s < due && n + 10 <= buf.size(); ++s)
                n += framer->encode({e.words[s % e.words.size()], static_cast<std::uint8_t>(p & 1),
                                     static_cast<std::uint32_t>(s & 0x7FFFFFFF)},
                                    std::span(buf).subspan(n));
            std::size_t off = 0;
            while (off < n) {
                const ssize_t w = ::write(masters[p], buf.data() + off, n - off);
                if (w > 0) off += static_cast<std::size_t>(w);
                else ::usleep(200);
            }
            sent[p] += n / 10;
            done = done && sent[p] == total;
        }
        ::usleep(1000);
    }
    ::sleep(2);  // keep the masters open until the reader has drained
    std::_Exit(0);
}

struct PortSink final : a429::WordSink {
    const Expected* e = nullptr;
    std::array<a429::BnrScale, 256>* scale = nullptr;
    std::uint64_t next = 0, received = 0, out_of_order = 0, bad_values = 0;
    double sum = 0;
    void on_word(const a429::ReceivedWord& w) override {
        if (*w.timestamp_us != (next & 0x7FFFFFFF)) ++out_of_order;
        next = *w.timestamp_us + 1u;
        ++received;
        const std::uint8_t label = a429::label_of(w.word);
        const double v = e->view[label] ? (*scale)[label](w.word) : NAN;
        if (v != e->values[(next - 1) % e->values.size()]) ++bad_values;
        sum += v;
    }
};

double cpu_s() {
    rusage r{};
    getrusage(RUSAGE_SELF, &r);
    return static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) +
           static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec) * 1e-6;
}

void BM_pty16_cobs_921600(benchmark::State& state) {
    const char* env = std::getenv("HILGATE_PTY_BENCH_S");
    const double seconds = env ? std::atof(env) : 5.0;
    const double batch_ms = static_cast<double>(state.range(0));  // reader sleeps this long between epoll rounds
    const Expected e;
    std::array<a429::BnrScale, 256> scale{};
    for (std::size_t i = 0; i < 256; ++i)
        if (e.view[i] && e.view[i]->encoding == a429::Encoding::bnr) scale[i] = a429::BnrScale::of(*e.view[i]);
    for (auto _ : state) {
        std::array<int, kPorts> masters{};
        std::vector<std::unique_ptr<serial::ByteStream>> ports;
        std::vector<std::unique_ptr<a429::Framer>> framers;
        std::vector<PortSink> sinks(kPorts);
        const int ep = epoll_create1(EPOLL_CLOEXEC);
        for (int p = 0; p < kPorts; ++p) {
            int slave = -1;
            openpty(&masters[p], &slave, nullptr, nullptr, nullptr);
            ports.push_back(std::move(*serial::open_serial(ttyname(slave), {})));
            ::close(slave);
            framers.push_back(std::move(*a429::make_framer("cobs")));
            sinks[p].e = &e;
            sinks[p].scale = &scale;
            epoll_event ev{EPOLLIN, {.u32 = static_cast<std::uint32_t>(p)}};
            epoll_ctl(ep, EPOLL_CTL_ADD, ports[p]->fd(), &ev);
        }
        const pid_t child = fork();
        if (child == 0) writer(masters, seconds, e);
        for (int m : masters) ::close(m);
        const auto expected_each = static_cast<std::uint64_t>(seconds * kWordsPerSecond);
        std::array<std::byte, 16384> buf{};
        std::uint64_t wakeups = 0, reads = 0, received = 0;
        const double cpu0 = cpu_s(), t0 = now_s();
        while (received < expected_each * kPorts && now_s() - t0 < seconds + 3) {
            std::array<epoll_event, kPorts> events{};
            const int n = epoll_wait(ep, events.data(), kPorts, 100);
            ++wakeups;
            for (int i = 0; i < n; ++i) {
                const auto p = events[static_cast<std::size_t>(i)].data.u32;
                for (;;) {
                    auto got = ports[p]->read(buf);
                    if (!got || *got == 0) break;
                    ++reads;
                    framers[p]->feed(std::span(buf).first(*got), sinks[p]);
                    if (*got < buf.size()) break;
                }
            }
            received = 0;
            for (const auto& s : sinks) received += s.received;
            if (batch_ms > 0) ::usleep(static_cast<useconds_t>(batch_ms * 1000));
        }
        const double cpu = cpu_s() - cpu0, wall = now_s() - t0;
        ::kill(child, SIGKILL);
        ::waitpid(child, nullptr, 0);
        ::close(ep);
        std::uint64_t disorder = 0, bad = 0, framing = 0;
        for (int p = 0; p < kPorts; ++p) {
            disorder += sinks[p].out_of_order;
            bad += sinks[p].bad_values;
            framing += framers[p]->counters().framing_errors + framers[p]->counters().garbage_bytes;
        }
        state.SetIterationTime(wall);
        state.counters["words_per_s"] = static_cast<double>(received) / seconds;
        state.counters["lost"] = static_cast<double>(expected_each * kPorts - received);
        state.counters["out_of_order"] = static_cast<double>(disorder);
        state.counters["bad_values"] = static_cast<double>(bad);
        state.counters["framing"] = static_cast<double>(framing);
        state.counters["cpu_pct_one_core"] = 100.0 * cpu / wall;
        state.counters["wakeups_per_s"] = static_cast<double>(wakeups) / wall;
        state.counters["reads_per_s"] = static_cast<double>(reads) / wall;
        if (received != expected_each * kPorts || disorder || bad) state.SkipWithError("words lost or wrong");
    }
}

}  // namespace

// Argument: milliseconds the reader waits between epoll rounds (0 = wake on every write; 2 = a 2 ms tick).
BENCHMARK(BM_pty16_cobs_921600)->Arg(0)->Arg(2)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
BENCHMARK_MAIN();
