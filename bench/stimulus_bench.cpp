// Stimulus set-points per second with write-then-verify over a real TCP socket on loopback: the session's
// command (set-point, error queue, set-point read back) and measure, against the emulated ADTS 405
// (bridge/stimulus/instrument) served by a thread of this process, as `hilgate emulate testset` serves it.
#include <benchmark/benchmark.h>
#include "bridge/stimulus/instrument_server.hpp"
#include "bridge/stimulus/session.hpp"
#include "drivers/net/tcp_stream.hpp"

using namespace hilgate;

namespace {

void BM_SetpointVerifiedTcp(benchmark::State& state) {
    const stimulus::BackgroundInstrument served("druck-adts405");
    const auto profile = stimulus::load_profile("druck-adts405");
    auto stream = net::connect_tcp("127.0.0.1", served.port(), serial::Clock::now() + std::chrono::seconds(2));
    if (!stream) {
        state.SkipWithError(stream.error().message.c_str());
        return;
    }
    stimulus::StreamLink link(std::move(*stream), profile.terminator);
    stimulus::Session session(profile, link);
    if (!session.start({6000.0, 300.0})) {
        state.SkipWithError("start failed");
        return;
    }
    double altitude = 1000;
    for (auto _ : state) {
        altitude += 0.5;
        if (!session.command(0, altitude) || !session.measure(0)) {
            state.SkipWithError("a set-point failed");
            return;
        }
    }
    state.SetItemsProcessed(state.iterations());  // set-points, each written, verified and read back
    state.counters["lines_per_setpoint"] =
        static_cast<double>(session.commands()) / static_cast<double>(state.iterations() + 1);
}
BENCHMARK(BM_SetpointVerifiedTcp)->UseRealTime()->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
