// Two programs in one. Without --forward: Google Benchmark of the CAN frame path (CANaerospace decode and
// re-encode, candump line formatting). With --forward IN:OUT (repeatable): a minimal forwarder, one epoll
// loop over SocketCanBus inputs, decode -> republish each frame to its output, for the VM measurement in
// tests/vm/can_forward_perf_bench.sh (and the bridge's later). Prints its counters as JSON at the end.
#include <benchmark/benchmark.h>
#include <sys/epoll.h>

#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "drivers/can/canaerospace.hpp"
#include "drivers/can/candump_log.hpp"
#include "drivers/socketcan/socketcan_bus.hpp"

using namespace hilgate;

namespace {

// Decode -> republish: the value is re-encoded by this node with its own rolling message code per id.
struct Republisher {
    std::uint8_t node_id = 1;
    std::array<std::uint8_t, 2048> next_code{};
    std::uint64_t decode_errors = 0;
    bool operator()(const can::CanFrame& in, can::CanFrame& out) {
        const auto m = canas::parse(in);
        if (!m) return ++decode_errors, false;
        const auto v = canas::value_of(*m);
        if (!v) return ++decode_errors, false;
        const auto re = canas::make_message(m->id, node_id, v->type, m->service_code, next_code[m->id]++,
                                            std::span(v->element.data(), v->count));
        if (!re) return ++decode_errors, false;
        out = canas::to_frame(*re);
        return true;
    }
};

can::CanFrame sample_frame() {
    const double ias = 51.5;
    return canas::to_frame(*canas::make_message(315, 10, canas::DataType::float_, 0, 7, std::span(&ias, 1)));
}

void BM_CanaerospaceRepublish(benchmark::State& state) {
    Republisher r;
    const can::CanFrame in = sample_frame();
    can::CanFrame out;
    for (auto _ : state) {
        benchmark::DoNotOptimize(r(in, out));
        benchmark::DoNotOptimize(out);
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CanaerospaceRepublish);

void BM_CandumpFormat(benchmark::State& state) {
    can::CanFrame f = sample_frame();
    f.timestamp_ns = 1436509052249713000;
    can::LogLineBuffer buf;
    for (auto _ : state) benchmark::DoNotOptimize(can::format_log_line(f, "vcan0", buf));
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CandumpFormat);

void BM_CandumpParse(benchmark::State& state) {
    const std::string line = "(1436509052.249713) vcan0 13B#0A020007424E0000";
    for (auto _ : state) benchmark::DoNotOptimize(can::parse_log_line(line));
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CandumpParse);

std::atomic<bool> g_stop{false};
void on_signal(int) {
    g_stop = true;
}

struct Pair {
    std::unique_ptr<can::SocketCanBus> in, out;
    std::uint64_t forwarded = 0, send_failures = 0;
};

int fail(const std::string& what) {
    std::fprintf(stderr, "bench_can_forward: %s\n", what.c_str());
    return 2;
}

// Up to one receive batch is republished and sent with one sendmmsg: two system calls per batch, not per
// frame.
void drain(Pair& p, Republisher& republish, bool raw) {
    std::array<can::CanFrame, can::SocketCanBus::kBatch> out;
    can::CanFrame in;
    for (bool more = true; more;) {
        std::size_t n = 0;
        while (n < out.size()) {
            auto got = p.in->receive(in);
            if (!got || !*got) {
                more = false;
                break;
            }
            if (raw)
                out[n++] = in;
            else if (republish(in, out[n]))
                ++n;
        }
        if (n == 0) continue;
        const auto before = p.out->counters().tx_frames;
        (void)p.out->send_batch(std::span(out.data(), n),
                                std::chrono::steady_clock::now() + std::chrono::milliseconds(20));
        const auto sent = p.out->counters().tx_frames - before;
        p.forwarded += sent;
        p.send_failures += n - sent;
    }
}

void report(const std::vector<Pair>& pairs, const Republisher& r) {
    std::printf("{\"decode_errors\":%llu,\"pairs\":[", static_cast<unsigned long long>(r.decode_errors));
    for (std::size_t i = 0; i < pairs.size(); ++i) {
        const auto& p = pairs[i];
        const auto& ci = p.in->counters();
        const auto& co = p.out->counters();
        std::printf(
            "%s{\"in\":\"%s\",\"out\":\"%s\",\"rx\":%llu,\"forwarded\":%llu,\"send_failures\":%llu,"
            "\"kernel_dropped\":%llu,\"rx_batches\":%llu,\"enobufs_retries\":%llu,\"tx_dropped\":%llu,"
            "\"rcvbuf_bytes\":%d}",
            i ? "," : "", p.in->interface().c_str(), p.out->interface().c_str(),
            static_cast<unsigned long long>(ci.rx_frames), static_cast<unsigned long long>(p.forwarded),
            static_cast<unsigned long long>(p.send_failures), static_cast<unsigned long long>(ci.rx_dropped),
            static_cast<unsigned long long>(ci.rx_batches),
            static_cast<unsigned long long>(co.tx_enobufs_retries),
            static_cast<unsigned long long>(co.tx_dropped), p.in->receive_buffer_bytes());
    }
    std::printf("]}\n");
}

int forward(int argc, char** argv) {
    std::vector<Pair> pairs;
    Republisher republish;
    bool raw = false;
    double duration_s = 0;
    const can::SocketCanSettings settings{.receive_buffer_bytes = 4 << 20,
                                          .tx_retry_budget = std::chrono::milliseconds(20)};
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const bool has_value = i + 1 < argc;
        if (a == "--raw") {
            raw = true;
        } else if (a == "--node-id" && has_value) {
            republish.node_id = static_cast<std::uint8_t>(std::stoi(argv[++i]));
        } else if (a == "--duration" && has_value) {
            duration_s = std::stod(argv[++i]);
        } else if (a == "--forward" && has_value) {
            const std::string spec = argv[++i];
            const auto colon = spec.find(':');
            if (colon == std::string::npos) return fail("--forward IN:OUT");
            auto in = can::SocketCanBus::open(spec.substr(0, colon), settings);
            auto out = can::SocketCanBus::open(spec.substr(colon + 1), settings);
            if (!in || !out)
                return fail("cannot open " + spec + ": " + std::strerror((in ? out : in).error().os_errno));
            pairs.push_back(Pair{std::move(*in), std::move(*out)});
        } else {
            return fail("unknown argument " + a);
        }
    }
    const int ep = ::epoll_create1(EPOLL_CLOEXEC);
    for (std::size_t i = 0; i < pairs.size(); ++i) {
        epoll_event ev{EPOLLIN, {.u64 = i}};
        ::epoll_ctl(ep, EPOLL_CTL_ADD, pairs[i].in->fd(), &ev);
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::fprintf(stderr, "bench_can_forward: ready\n");  // scripts wait for this before they send
    const auto end =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s > 0 ? duration_s : 1e9);
    std::array<epoll_event, 8> events;
    while (!g_stop && std::chrono::steady_clock::now() < end) {
        const int n = ::epoll_wait(ep, events.data(), static_cast<int>(events.size()), 100);
        for (int k = 0; k < n; ++k)
            drain(pairs[events[static_cast<std::size_t>(k)].data.u64], republish, raw);
    }
    for (auto& p : pairs) drain(p, republish, raw);  // what arrived before the stop signal
    report(pairs, republish);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    for (int i = 1; i < argc; ++i)
        if (std::strcmp(argv[i], "--forward") == 0) return forward(argc, argv);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
