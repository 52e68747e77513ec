// The seed's full sensor suite at 100 Hz (target >= 10,000x real time on one core) and a 12-satellite GNSS
// solve (target < 20 us). Real-time factor = simulated seconds / wall seconds, reported as the `realtime_x`
// counter.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "models/processing/altitude_blender.hpp"
#include "models/processing/ins_gnss_filter.hpp"
#include "models/sensors/gnss.hpp"
#include "models/sensors/sensor_model.hpp"
#include "models/truth/flight_profile.hpp"

using namespace hilgate::models;

namespace {
constexpr double kDt = 0.01;  // 100 Hz

// All eleven sections of the seed (the astro section has two instruments) with their default parameters.
constexpr const char* kSuite[] = {"ins",
                                  "heading",
                                  "air_data",
                                  "doppler",
                                  "short_range_nav",
                                  "hyperbolic_nav",
                                  "radar",
                                  "inter_aircraft",
                                  "astro_compass",
                                  "astro_orientator",
                                  "gnss",
                                  "baro_altimeter",
                                  "radio_altimeter"};

// Continuous manoeuvring: climbing right turns and descending left turns of one minute each, a third of the
// time in transitions, so heading, height, speeds and attitude change on every step (the demo flight has
// long steady segments, whose unchanged quantities the truth's memos skip).
FlightProfile manoeuvring() {
    std::vector<Segment> segments;
    for (int i = 0; i < 100; ++i) {
        segments.push_back({SegmentKind::climb, 60.0, 130.0, 1.5, 2.0, 20.0});
        segments.push_back({SegmentKind::descent, 60.0, 110.0, -1.5, -3.0, 20.0});
    }
    ProfileSettings settings;
    settings.field_elevation_m = 1500.0;
    return FlightProfile(settings, segments);
}

struct Suite {
    FlightProfile truth;
    std::vector<std::unique_ptr<SensorModel>> sensors;
    SensorModel* ins = nullptr;
    SensorModel* gnss = nullptr;
    SensorModel* baro = nullptr;
    SensorModel* radio = nullptr;
    InsGnssFilter filter;
    AltitudeBlender blender;
    long step = 0;
    double sink = 0.0;

    explicit Suite(FlightProfile profile = FlightProfile::demo()) : truth(std::move(profile)) {
        std::uint64_t seed = 1;
        for (const char* type : kSuite) sensors.push_back(make_sensor(type, {}, seed++));
        ins = sensors[0].get();
        gnss = sensors[10].get();
        baro = sensors[11].get();
        radio = sensors[12].get();
    }
    void tick(bool with_truth_only = false) {
        const TruthState s = truth.at(static_cast<double>(step) * kDt);
        ++step;
        if (with_truth_only) {
            sink += s.height_m;
            return;
        }
        for (auto& m : sensors) m->step(s, kDt);
        const auto est = blender.update(
            kDt, baro->realisation(0),
            radio->available(0) ? std::optional(radio->realisation(0)) : std::nullopt, s.terrain_height_m);
        filter.propagate(kDt, s.a_north_mps2, s.a_east_mps2, s.lat_rad, s.height_m);
        if (step % 100 == 0) {  // GNSS fixes at 1 Hz
            NavSolution i{ins->realisation(0), ins->realisation(1), ins->realisation(2), ins->realisation(3),
                          ins->realisation(4)};
            NavSolution g{gnss->realisation(0), gnss->realisation(1), gnss->realisation(3),
                          gnss->realisation(4), 0.0};
            sink += filter.update(i, g);
        }
        sink += est.altitude_m;
    }
};

void BM_FullSuite100Hz(benchmark::State& state) {
    Suite suite;
    for (auto _ : state) suite.tick();
    benchmark::DoNotOptimize(suite.sink);
    state.counters["realtime_x"] =
        benchmark::Counter(static_cast<double>(state.iterations()) * kDt, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FullSuite100Hz);

void BM_FullSuiteManoeuvring100Hz(benchmark::State& state) {
    Suite suite(manoeuvring());
    for (auto _ : state) suite.tick();
    benchmark::DoNotOptimize(suite.sink);
    state.counters["realtime_x"] =
        benchmark::Counter(static_cast<double>(state.iterations()) * kDt, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FullSuiteManoeuvring100Hz);

// One hour of flight (360,000 steps) per iteration: the target is < 0.36 s.
void BM_OneHourOfFlight(benchmark::State& state) {
    for (auto _ : state) {
        Suite suite;
        for (int k = 0; k < 360000; ++k) suite.tick();
        benchmark::DoNotOptimize(suite.sink);
    }
}
BENCHMARK(BM_OneHourOfFlight)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_TruthOnly100Hz(benchmark::State& state) {
    Suite suite;
    for (auto _ : state) suite.tick(true);
    benchmark::DoNotOptimize(suite.sink);
}
BENCHMARK(BM_TruthOnly100Hz);

void BM_TruthOnlyManoeuvring100Hz(benchmark::State& state) {
    Suite suite(manoeuvring());
    for (auto _ : state) suite.tick(true);
    benchmark::DoNotOptimize(suite.sink);
}
BENCHMARK(BM_TruthOnlyManoeuvring100Hz);

void BM_SensorStep(benchmark::State& state) {
    FlightProfile truth = FlightProfile::demo();
    auto model = make_sensor(kSuite[state.range(0)], {}, 1);
    std::vector<TruthState> states;
    for (int k = 0; k < 60000; ++k) states.push_back(truth.at(k * kDt));
    std::size_t k = 0;
    for (auto _ : state) {
        model->step(states[k], kDt);
        benchmark::DoNotOptimize(model->realisation(0));
        if (++k == states.size()) k = 0;
    }
    state.SetLabel(kSuite[state.range(0)]);
    // One model alone, the 35 MB of precomputed states streamed from memory included.
    state.counters["realtime_x"] =
        benchmark::Counter(static_cast<double>(state.iterations()) * kDt, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SensorStep)->DenseRange(0, 12);

std::vector<gnss::Observation> twelve_satellites() {
    const wgs84::Geodetic here{50.4 * wgs84::kDeg, 30.45 * wgs84::kDeg, 500.0};
    const auto rx = wgs84::ecef_from_geodetic(here);
    std::vector<gnss::Observation> obs;
    for (int i = 0; i < 12; ++i) {
        const double az = i * 30.0 * wgs84::kDeg, el = (15.0 + 6.0 * i) * wgs84::kDeg;
        const auto d = wgs84::ecef_delta_from_ned(
            here, {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el)});
        gnss::Observation o;
        for (int k = 0; k < 3; ++k) o.position_m[k] = rx[k] + 2.02e7 * d[k];
        o.velocity_mps = {1000.0 * std::cos(i), 2000.0 * std::sin(i), 500.0};
        o.pseudorange_m = 2.02e7 + 1234.0 + 0.7 * std::sin(3.0 * i);
        o.pseudorange_rate_mps = 2.0 * d[0] + 0.01 * i;
        o.has_rate = true;
        obs.push_back(o);
    }
    return obs;
}

void BM_GnssSolve12(benchmark::State& state) {
    const auto obs = twelve_satellites();
    for (auto _ : state) {
        auto sol = gnss::solve(obs);
        benchmark::DoNotOptimize(sol);
    }
}
BENCHMARK(BM_GnssSolve12);

}  // namespace

BENCHMARK_MAIN();
