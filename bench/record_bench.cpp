// The SQLite recorder under load: the cost of on_sample on the frame path (a copy into the ring), the
// writer's sustained throughput into SQLite (WAL, batched transactions), and a paced 50,000 samples/s run
// that must drop nothing while the caller's per-call latency stays flat. Records go to $TMPDIR (default
// /tmp).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <toml++/toml.h>
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/record/sqlite_recorder.hpp"

namespace hilgate::cli {
extern const std::string_view kDemoToml;
}

namespace {

using namespace hilgate;
using Clock = std::chrono::steady_clock;

const config::BridgeConfig& demo() {
    static const auto c =
        config::parse_bridge_config(toml::parse(cli::kDemoToml, std::string_view("demo.toml")), "demo.toml");
    return c;
}

std::string db_path(const char* name) {
    const char* tmp = std::getenv("TMPDIR");
    return std::string(tmp ? tmp : "/tmp") + "/hilgate-bench-" + name + ".db";
}

void remove_db(const std::string& path) {
    for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(path + s);
}

engine::SampleRecord sample(std::uint64_t i) {
    engine::SampleRecord s{};
    s.parameter = i % demo().parameters.size();
    s.t_capture_s = static_cast<double>(i) * 2e-5;
    s.t_publish_ns = 1'700'000'000'000'000'000 + static_cast<std::int64_t>(i);
    s.raw = 0x657E40C1u ^ static_cast<std::uint32_t>(i);
    s.measured = 1000.0 + static_cast<double>(i % 977);
    s.expected = 1000.0 + static_cast<double>(i % 983);
    s.sigma = 2.5;
    s.residual = s.measured - s.expected;
    s.ratio = s.residual * s.residual / (25 * s.sigma * s.sigma);
    s.decision.value = s.measured;
    return s;
}

// The frame-path cost: on_sample while the writer drains (a full ring makes it a counted drop, reported).
void BM_OnSample(benchmark::State& state) {
    const auto path = db_path("on-sample");
    auto rec = record::SqliteRecorder::open(path, demo());
    std::uint64_t i = 0;
    for (auto _ : state) rec->on_sample(sample(i++));
    rec->finish(record::RunTotals{}, engine::Summary{});
    const auto c = rec->counters();
    state.counters["dropped_fraction"] = static_cast<double>(c.samples_dropped) / static_cast<double>(i);
    state.SetItemsProcessed(static_cast<std::int64_t>(i));
    remove_db(path);
}
BENCHMARK(BM_OnSample);

// Sustained writer throughput: the producer waits (outside the recorder) when the ring is half full, so every
// sample is written; time runs until finish() has committed the last one.
void BM_WriterThroughput(benchmark::State& state) {
    const auto n = static_cast<std::uint64_t>(state.range(0));
    for (auto _ : state) {
        const auto path = db_path("throughput");
        auto rec = record::SqliteRecorder::open(path, demo());
        const auto t0 = Clock::now();
        for (std::uint64_t i = 0; i < n; ++i) {
            if (i % 1024 == 0)
                while (rec->counters().samples_queued - rec->counters().samples_written > (1u << 15))
                    std::this_thread::sleep_for(std::chrono::microseconds(200));
            rec->on_sample(sample(i));
        }
        rec->finish(record::RunTotals{}, engine::Summary{});
        const double s = std::chrono::duration<double>(Clock::now() - t0).count();
        state.SetIterationTime(s);
        state.counters["dropped"] = static_cast<double>(rec->counters().samples_dropped);
        state.counters["db_MB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
        remove_db(path);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(n) * state.iterations());
}
BENCHMARK(BM_WriterThroughput)->Arg(1'000'000)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);

// The full-bench load: 50,000 samples/s for 4 s in 1 ms bursts of 50, as the event loop would deliver them.
// Nothing may be dropped; the latency of each on_sample call is measured.
void BM_Paced50k(benchmark::State& state) {
    for (auto _ : state) {
        const auto path = db_path("paced");
        auto rec = record::SqliteRecorder::open(path, demo());
        std::vector<double> ns;
        ns.reserve(200'000);
        std::uint64_t i = 0;
        auto next = Clock::now();
        for (int ms = 0; ms < 4000; ++ms) {
            for (int k = 0; k < 50; ++k) {
                const auto a = Clock::now();
                rec->on_sample(sample(i++));
                ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - a).count());
            }
            next += std::chrono::milliseconds(1);
            std::this_thread::sleep_until(next);
        }
        rec->finish(record::RunTotals{}, engine::Summary{});
        std::sort(ns.begin(), ns.end());
        const auto c = rec->counters();
        state.counters["samples"] = static_cast<double>(i);
        state.counters["dropped"] = static_cast<double>(c.samples_dropped);
        state.counters["written"] = static_cast<double>(c.samples_written);
        state.counters["max_queue_fill"] = static_cast<double>(c.max_queue_fill);
        state.counters["p50_ns"] = ns[ns.size() / 2];
        state.counters["p99_ns"] = ns[ns.size() * 99 / 100];
        state.counters["p999_ns"] = ns[ns.size() * 999 / 1000];
        state.counters["max_ns"] = ns.back();
        remove_db(path);
    }
}
BENCHMARK(BM_Paced50k)->Iterations(1)->Unit(benchmark::kMillisecond);

double cpu_s(int who) {
    rusage u{};
    getrusage(who, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

// The writer's CPU at the full-bench mix the latency harness records (40,000 samples/s and 80,000 raw
// frames/s, in 1 ms bursts, for 4 s): what recording takes from the bridge's cores (process CPU less this
// thread's, so the writer's and SQLite's own).
void BM_WriterCpuFullBench(benchmark::State& state) {
    for (auto _ : state) {
        const auto path = db_path("writer-cpu");
        auto rec = record::SqliteRecorder::open(path, demo());
        engine::FrameRecord can{};
        can.kind = engine::FrameKind::can_frame, can.len = 8;
        const double p0 = cpu_s(RUSAGE_SELF), t0 = cpu_s(RUSAGE_THREAD);
        const auto w0 = Clock::now();
        auto next = w0;
        std::uint64_t i = 0, frames = 0;
        for (int ms = 0; ms < 4000; ++ms) {
            for (int k = 0; k < 40; ++k) rec->on_sample(sample(i++));
            for (int k = 0; k < 80; ++k, ++frames) {
                can.id = 300 + static_cast<std::uint32_t>(frames % 80);
                can.t_capture_s = static_cast<double>(ms) * 1e-3;
                can.data[7] = static_cast<std::uint8_t>(frames);
                rec->on_frame(can);
            }
            next += std::chrono::milliseconds(1);
            std::this_thread::sleep_until(next);
        }
        rec->finish(record::RunTotals{}, engine::Summary{});
        const double wall = std::chrono::duration<double>(Clock::now() - w0).count();
        const double writer = (cpu_s(RUSAGE_SELF) - p0) - (cpu_s(RUSAGE_THREAD) - t0);
        const auto c = rec->counters();
        state.counters["writer_cpu_pct"] = 100 * writer / wall;
        state.counters["us_per_row"] = 1e6 * writer / static_cast<double>(i + frames);
        state.counters["dropped"] = static_cast<double>(c.samples_dropped + c.frames_dropped);
        state.counters["db_MB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
        remove_db(path);
    }
}
BENCHMARK(BM_WriterCpuFullBench)->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
