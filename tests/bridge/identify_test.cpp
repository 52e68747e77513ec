// The identify core: ADEV against the definition, chi-squared quantiles against tables, ARX recovery of
// first- and second-order links, Gauss-Markov recovery, no-excitation, grading and the NaN-free JSON.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "bridge/identify/allan.hpp"
#include "bridge/identify/dynamics.hpp"
#include "bridge/identify/errors.hpp"
#include "bridge/identify/grading.hpp"
#include "bridge/identify/identify.hpp"
#include "models/errors/links.hpp"
#include "models/errors/processes.hpp"
#include "models/errors/rng.hpp"

using namespace hilgate;
using namespace hilgate::identify;

namespace {

// Truth with steps every 4 s between levels spread over 200 units.
std::vector<double> step_truth(std::size_t n, double ts) {
    std::vector<double> u(n);
    for (std::size_t k = 0; k < n; ++k) u[k] = 100.0 * ((static_cast<int>(k * ts / 4.0) * 7) % 5 - 2);
    return u;
}

double allan_by_definition(const std::vector<double>& y, std::size_t m) {
    double sum = 0;
    std::size_t count = 0;
    for (std::size_t k = 0; k + 2 * m <= y.size(); ++k) {
        double a = 0, b = 0;
        for (std::size_t i = 0; i < m; ++i) a += y[k + i], b += y[k + m + i];
        const double d = (b - a) / static_cast<double>(m);
        sum += d * d;
        ++count;
    }
    return std::sqrt(sum / (2.0 * static_cast<double>(count)));
}

}  // namespace

TEST_CASE("overlapping ADEV equals the average-difference definition at every octave") {
    models::Rng rng(3);
    std::vector<double> y(1000);
    for (auto& v : y) v = 5.0 + rng.normal(1.0);
    const auto pts = overlapping_adev(y, 1.0);
    REQUIRE(pts.size() == 9);  // m = 1 .. 256, 2m <= 1000
    for (const auto& p : pts) {
        const auto m = static_cast<std::size_t>(p.tau_s);
        CHECK(p.adev == doctest::Approx(allan_by_definition(y, m)).epsilon(1e-12));
        CHECK(p.n == static_cast<long long>(y.size() + 1 - 2 * m));
        CHECK(p.ci_low < p.adev);
        CHECK(p.ci_high > p.adev);
    }
}

TEST_CASE("white noise reads as slope -1/2 with N = sigma sqrt(tau0)") {
    models::Rng rng(11);
    std::vector<double> y(200000);
    for (auto& v : y) v = rng.normal(2.0);
    const auto pts = overlapping_adev(y, 0.01);
    const auto terms = read_noise_terms(pts, 2000);
    REQUIRE(terms.white);
    CHECK(terms.white->value == doctest::Approx(2.0 * std::sqrt(0.01)).epsilon(0.03));
    CHECK_FALSE(terms.random_walk);
}

TEST_CASE("chi-squared quantiles match the tables") {
    CHECK(chi_squared_quantile(0.975, 10) == doctest::Approx(20.483).epsilon(1e-4));
    CHECK(chi_squared_quantile(0.025, 10) == doctest::Approx(3.247).epsilon(1e-3));
    CHECK(chi_squared_quantile(0.025, 1) == doctest::Approx(0.000982).epsilon(1e-2));
    CHECK(chi_squared_quantile(0.975, 1) == doctest::Approx(5.024).epsilon(1e-3));
}

TEST_CASE("ARX recovers a first-order lag with noise before the link") {
    const double ts = 0.01, t_c = 0.35;
    const auto u = step_truth(20000, ts);
    models::FirstOrderLag lag(t_c);
    models::Rng rng(5);
    std::vector<double> y;
    for (double v : u) y.push_back(lag.step(v + 3.0 + rng.normal(2.0), ts));
    const auto d = identify_dynamics(u, y, ts, 1);
    REQUIRE(d.identifiable);
    CHECK(d.time_constant_s->value == doctest::Approx(t_c).epsilon(0.03));
    CHECK(d.time_constant_s->ci_low < t_c);
    CHECK(d.time_constant_s->ci_high > t_c);
    CHECK(d.delay_s.value == 0);
    REQUIRE(d.step);
    CHECK(*d.step->time_constant_s == doctest::Approx(t_c).epsilon(0.1));
}

TEST_CASE("ARX recovers omega and zeta of a second-order link and a pure delay") {
    const double ts = 0.01, omega = 12.0, zeta = 0.72;
    const auto u = step_truth(30000, ts);
    models::SecondOrderLink link(omega, zeta);
    models::Rng rng(9);
    std::vector<double> y(u.size());
    const std::size_t delay = 3;
    for (std::size_t k = 0; k < u.size(); ++k)
        y[k] = link.step(u[k >= delay ? k - delay : 0] + rng.normal(1.0), ts);
    const auto d = identify_dynamics(u, y, ts, 0);
    REQUIRE(d.identifiable);
    CHECK(d.order == 2);
    CHECK(d.omega_radps->value == doctest::Approx(omega).epsilon(0.03));
    CHECK(d.zeta->value == doctest::Approx(zeta).epsilon(0.03));
    CHECK(d.delay_s.value == doctest::Approx(delay * ts));
    CHECK(d.fit_percent > 95);
}

TEST_CASE("a constant truth is not identifiable, with the reason") {
    std::vector<double> u(5000, 10.0), y(5000);
    models::Rng rng(1);
    for (auto& v : y) v = 10.0 + rng.normal(0.1);
    const auto d = identify_dynamics(u, y, 0.01, 1);
    CHECK_FALSE(d.identifiable);
    CHECK(d.reason.find(kNoExcitation) == 0);
}

TEST_CASE("Gauss-Markov sigma and tau from a record 100 tau long") {
    const double ts = 0.1, tau = 20.0, sigma = 2.0;
    const std::size_t n = static_cast<std::size_t>(100 * tau / ts);
    models::GaussMarkov gm(sigma, tau);
    models::Rng rng(21);
    std::vector<double> u(n, 50.0), y(n);
    for (std::size_t k = 0; k < n; ++k) y[k] = u[k] + 1.5 + gm.step(ts, rng) + rng.normal(0.3);
    ErrorOptions o;
    o.settle_s = ts;
    const auto e = identify_errors(u, y, u, ts, o);
    REQUIRE(e.gm_sigma);
    CHECK(e.gm_sigma->value == doctest::Approx(sigma).epsilon(0.15));
    CHECK(e.gm_tau_s->value == doctest::Approx(tau).epsilon(0.25));
    CHECK(e.white_sigma.value == doctest::Approx(0.3).epsilon(0.1));
    CHECK_FALSE(e.scale_factor);  // a constant truth has no scale to regress on
    CHECK(std::abs(e.bias.value - 1.5) < 3 * e.bias.std_error);
}

TEST_CASE("grading against the seed's range and the configured value") {
    const SeedRange* omega = nullptr;
    for (const auto& r : seed_ranges()) {
        CHECK(r.lo < r.hi);
        CHECK_FALSE(r.source.empty());
        if (r.type == "air_data" && r.output == "pressure_altitude_m" && r.parameter == "omega_radps")
            omega = &r;
    }
    REQUIRE(omega);
    CHECK(grade_seed("altitude_omega_radps", make_estimate(12.0, 0.1), *omega).verdict == Verdict::pass);
    const Grade fail = grade_seed("altitude_omega_radps", make_estimate(20.0, 0.1), *omega);
    CHECK(fail.verdict == Verdict::fail);
    CHECK(fail.margin == doctest::Approx(-5.0));
    CHECK(grade_seed("x", make_estimate(15.1, 0.1), *omega).verdict == Verdict::marginal);
    CHECK(grade_model("k", "zeta", make_estimate(0.75, 0.001), 0.75, 0.03).verdict == Verdict::pass);
    CHECK(grade_model("k", "zeta", make_estimate(0.85, 0.001), 0.75, 0.03).verdict == Verdict::fail);
}

TEST_CASE("the JSON of an output whose truth is constant holds no NaN") {
    Series s;
    s.ts = 0.1;
    s.truth.assign(1000, 3.0);
    models::Rng rng(2);
    for (std::size_t k = 0; k < 1000; ++k) s.y.push_back(3.0 + rng.normal(1.0));
    ChannelSpec spec;
    spec.sensor = "unit";
    spec.output = "value";
    const auto r = identify_output(spec, s);
    const std::string text = to_json(r).dump();
    CHECK(text.find("NaN") == std::string::npos);
    CHECK(text.find("nan") == std::string::npos);
    CHECK(text.find("not identifiable") != std::string::npos);
}

TEST_CASE("too short and constant series are rejected") {
    Series s;
    s.ts = 0.1;
    s.truth.assign(100, 1.0);
    s.y.assign(100, 1.0);
    CHECK_THROWS_WITH_AS(identify_output({}, s), doctest::Contains("too short"), std::invalid_argument);
    s.truth.assign(1000, 1.0);
    s.y.assign(1000, 1.0);
    CHECK_THROWS_WITH_AS(identify_output({}, s), doctest::Contains("constant signal"), std::invalid_argument);
}
