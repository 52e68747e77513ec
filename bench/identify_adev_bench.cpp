// Overlapping ADEV of 3.6 M samples (10 h at 100 Hz) on the octave grid: the issue asks < 1 s on one core.
// bench/identify_adev_numpy.py times a vectorised numpy estimator of the same definition on the same size.
#include <benchmark/benchmark.h>

#include <vector>

#include "bridge/identify/allan.hpp"
#include "models/errors/rng.hpp"

namespace {

void BM_OverlappingAdevOctave(benchmark::State& state) {
    std::vector<double> y(static_cast<std::size_t>(state.range(0)));
    hilgate::models::Rng rng(7);
    for (auto& v : y) v = rng.normal(1.0);
    for (auto _ : state) benchmark::DoNotOptimize(hilgate::identify::overlapping_adev(y, 0.01));
    state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_OverlappingAdevOctave)->Arg(3600000)->Unit(benchmark::kMillisecond);

}  // namespace
BENCHMARK_MAIN();
