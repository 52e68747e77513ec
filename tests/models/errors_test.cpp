// Error processes and dynamic links against their continuous-time definitions.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "models/errors/links.hpp"
#include "models/errors/processes.hpp"
#include "models/errors/rng.hpp"

using namespace hilgate::models;

namespace {
struct Stats {
    double mean = 0.0, var = 0.0;
};
Stats stats(const std::vector<double>& x) {
    Stats s;
    for (double v : x) s.mean += v;
    s.mean /= static_cast<double>(x.size());
    for (double v : x) s.var += (v - s.mean) * (v - s.mean);
    s.var /= static_cast<double>(x.size() - 1);
    return s;
}

// Natural frequency and damping from a simulated unit step: overshoot gives zeta, peak time gives omega.
void measure_second_order(double omega, double zeta, double dt, double& omega_meas, double& zeta_meas) {
    SecondOrderLink link(omega, zeta);
    link.reset(0.0);
    double peak = 0.0, t_peak = 0.0;
    for (int k = 1; k * dt < 20.0 / omega; ++k) {
        const double y = link.step(1.0, dt);
        if (y > peak) peak = y, t_peak = k * dt;
    }
    const double l = std::log(peak - 1.0);
    zeta_meas = -l / std::sqrt(M_PI * M_PI + l * l);
    omega_meas = M_PI / (t_peak * std::sqrt(1.0 - zeta_meas * zeta_meas));
}
}  // namespace

TEST_CASE("the normal generator is standard normal") {
    Rng rng(42);
    std::vector<double> x(1000000);
    for (auto& v : x) v = rng.normal();
    const auto s = stats(x);
    CHECK(std::abs(s.mean) < 0.005);
    CHECK(s.var == doctest::Approx(1.0).epsilon(0.01));
    int beyond3 = 0;
    for (double v : x) beyond3 += std::abs(v) > 3.0;
    // P(|x| > 3) = 0.0027 for a normal variable: the ziggurat's tail is right.
    CHECK(beyond3 / 1e6 == doctest::Approx(0.0027).epsilon(0.08));
}

TEST_CASE("one seed gives a bit-identical stream, another seed a different one") {
    Rng a(7), b(7), c(8);
    bool differs = false;
    for (int i = 0; i < 1000; ++i) {
        const double va = a.normal(), vb = b.normal(), vc = c.normal();
        REQUIRE(std::memcmp(&va, &vb, sizeof va) == 0);
        differs = differs || va != vc;
    }
    CHECK(differs);
}

TEST_CASE("first-order lag reaches 63.2 % at T at any step size") {
    for (double dt : {0.001, 0.01, 0.1, 0.5}) {
        FirstOrderLag lag(2.0);
        lag.reset(0.0);
        double y = 0.0;
        for (int k = 0; k < static_cast<int>(std::lround(2.0 / dt)); ++k) y = lag.step(1.0, dt);
        CHECK(y == doctest::Approx(1.0 - std::exp(-1.0)).epsilon(1e-12));
    }
}

TEST_CASE("second-order link: natural frequency and damping from a step within 2 %") {
    for (auto [omega, zeta] :
         {std::pair{12.5, 0.75}, std::pair{10.0, 0.7}, std::pair{15.0, 0.8}, std::pair{3.0, 0.3}}) {
        double om = 0.0, ze = 0.0;
        measure_second_order(omega, zeta, 1e-4, om, ze);
        CHECK(om == doctest::Approx(omega).epsilon(0.02));
        CHECK(ze == doctest::Approx(zeta).epsilon(0.02));
    }
}

TEST_CASE("second-order link matches the continuous step response at coarse steps (exact ZOH)") {
    const double w = 12.0, z = 0.7, dt = 0.05;
    SecondOrderLink link(w, z);
    link.reset(0.0);
    const double wd = w * std::sqrt(1 - z * z);
    for (int k = 1; k <= 40; ++k) {
        const double y = link.step(1.0, dt);
        const double t = k * dt;
        const double exact =
            1.0 - std::exp(-z * w * t) * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t));
        CHECK(y == doctest::Approx(exact).epsilon(1e-10));
    }
}

TEST_CASE("Gauss-Markov: stationary variance sigma^2, autocorrelation exp(-lag/tau)") {
    const double sigma = 2.0, tau = 5.0, dt = 0.1;
    GaussMarkov gm(sigma, tau);
    Rng rng(3);
    std::vector<double> x(400000);
    for (auto& v : x) v = gm.step(dt, rng);
    const auto s = stats(x);
    CHECK(s.var == doctest::Approx(sigma * sigma).epsilon(0.05));
    const std::size_t lag = static_cast<std::size_t>(tau / dt);
    double c = 0.0;
    for (std::size_t i = 0; i + lag < x.size(); ++i) c += (x[i] - s.mean) * (x[i + lag] - s.mean);
    c /= static_cast<double>(x.size() - lag);
    CHECK(c / s.var == doctest::Approx(std::exp(-1.0)).epsilon(0.05));
}

TEST_CASE("random walk variance grows as q^2 t; random constants redraw per interval") {
    std::vector<double> end(20000);
    for (std::size_t i = 0; i < end.size(); ++i) {
        RandomWalk rw(0.5);
        Rng rng(100 + i);
        for (int k = 0; k < 100; ++k) rw.step(0.1, rng);
        end[i] = rw.value();
    }
    CHECK(stats(end).var == doctest::Approx(0.25 * 10.0).epsilon(0.05));

    Rng rng(5);
    RandomConstant once(1.0, 0.0), every(1.0, 10.0);
    const double first_once = once.step(0.1, rng), first_every = every.step(0.1, rng);
    int changes = 0;
    double last = first_every;
    for (int k = 1; k < 1000; ++k) {
        CHECK(once.step(0.1, rng) == first_once);
        const double v = every.step(0.1, rng);
        changes += v != last;
        last = v;
    }
    CHECK(changes == 9);  // 100 s of 10 s intervals
}

TEST_CASE("random constants draw from the stream only when one is due") {
    Rng used(11), fresh(11);
    RandomConstant zero(0.0, 5.0);
    for (int k = 0; k < 1000; ++k) CHECK(zero.step(0.1, used) == 0.0);
    CHECK(used.next_u64() == fresh.next_u64());  // sigma 0 never draws
    RandomConstant once(2.0, 0.0);
    const double first = once.step(0.0, used);  // the first step draws, whatever its dt
    CHECK(first == 2.0 * fresh.normal());
    for (int k = 0; k < 1000; ++k) once.step(1.0, used);
    CHECK(used.next_u64() == fresh.next_u64());  // ... and a once-per-run constant never again
    RandomConstant every(1.0, 2.5);
    every.step(0.5, used);
    fresh.normal();
    for (int k = 0; k < 4; ++k) every.step(0.5, used);  // age 2.5 on the 4th: due
    CHECK(every.value() == fresh.normal());
    CHECK(used.next_u64() == fresh.next_u64());
}

TEST_CASE("integrated Gauss-Markov sigma matches Monte Carlo") {
    const double sigma = 1.0, tau = 20.0, t = 60.0, dt = 0.05;
    std::vector<double> integral(8000);
    for (std::size_t i = 0; i < integral.size(); ++i) {
        GaussMarkov gm(sigma, tau);
        Rng rng(900 + i);
        double acc = 0.0;
        for (int k = 0; k < static_cast<int>(t / dt); ++k) acc += gm.step(dt, rng) * dt;
        integral[i] = acc;
    }
    const double expect = integrated_markov_sigma(sigma, tau, t);
    CHECK(std::sqrt(stats(integral).var) == doctest::Approx(expect).epsilon(0.05));
}
