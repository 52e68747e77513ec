#include <doctest/doctest.h>

#include <cmath>

#include "bridge/validate/validator.hpp"

using namespace hilgate::validate;

namespace {
Observation obs(double t, double measured, double expected = 0, double sigma = 1) {
    Observation o;
    o.t_s = t;
    o.measured = measured;
    o.expected = expected;
    o.sigma = sigma;
    o.raw = static_cast<std::uint32_t>(t * 1000);
    return o;
}
}  // namespace

TEST_CASE("test ratio is r^2 / (k^2 sigma^2), the PX4/ArduPilot innovation test") {
    Validator v({}, 0, 0);
    v.observe(obs(0, 3.0, 1.0, 2.0));  // r = 2, k = 5, sigma = 2 -> 4 / 100
    CHECK(v.residual() == 2.0);
    CHECK(v.ratio() == doctest::Approx(0.04));
    ValidationSettings s;
    s.gate_sigma = 2;
    Validator v2(s, 0, 0);
    v2.observe(obs(0, 5.0, 0.0, 2.0));  // 25 / (4 * 4)
    CHECK(v2.ratio() == doctest::Approx(25.0 / 16.0));
}

TEST_CASE("a residual beyond the gate: OK -> SUSPECT at once, FAILED after confirm_s, OK after recover_s") {
    ValidationSettings s;  // k = 5, confirm 0.5 s, recover 3 s
    Validator v(s, 0, 0);
    double t = 0;
    for (; t < 1.0; t += 0.05) CHECK_FALSE(v.observe(obs(t, 0.5)));  // 0.5 sigma: fine
    CHECK(v.health() == Health::ok);
    auto first = v.observe(obs(t, 10.0));  // 10 sigma
    REQUIRE(first);
    CHECK(first->to == Health::suspect);
    CHECK((first->reasons & kResidual) != 0);
    std::optional<Transition> failed;
    for (t += 0.05; !failed && t < 3.0; t += 0.05) failed = v.observe(obs(t, 10.0));
    REQUIRE(failed);
    CHECK(failed->to == Health::failed);
    // Confirmed by the filtered ratio or by confirm_s of rejection, whichever comes first: never later.
    CHECK(failed->t_s - first->t_s <= s.confirm_s + 1e-9);
    const double failed_at = failed->t_s;
    std::optional<Transition> recovered;
    for (; !recovered && t < 20.0; t += 0.05) recovered = v.observe(obs(t, 0.2));
    REQUIRE(recovered);
    CHECK(recovered->to == Health::ok);
    CHECK(recovered->t_s - failed_at >= s.recover_s);
    CHECK(v.counters().transitions == 3);
}

TEST_CASE("a single outlier makes SUSPECT, not FAILED") {
    Validator v({}, 0, 0);
    double t = 0;
    for (; t < 1.0; t += 0.05) v.observe(obs(t, 0.1));
    v.observe(obs(t, 8.0));  // one 8-sigma spike
    CHECK(v.health() == Health::suspect);
    for (t += 0.05; t < 3.0; t += 0.05) v.observe(obs(t, 0.1));
    CHECK(v.health() == Health::ok);
    CHECK(v.counters().rejected == 1);
}

TEST_CASE("SSM failure warning fails at once; NCD is debounced") {
    Validator v({}, 0, 0);
    auto o = obs(0, 0);
    o.status_valid = false;
    o.failure_declared = true;
    auto t = v.observe(o);
    REQUIRE(t);
    CHECK(t->to == Health::failed);
    CHECK((t->reasons & kFailure) != 0);

    Validator n({}, 0, 0);
    auto ncd = obs(0, 0);
    ncd.status_valid = false;
    CHECK(n.observe(ncd)->to == Health::suspect);
    ncd.t_s = 0.25;
    CHECK_FALSE(n.observe(ncd));
    ncd.t_s = 0.6;
    CHECK(n.observe(ncd)->to == Health::failed);
    CHECK(n.counters().status_invalid == 3);
}

TEST_CASE("a value with bad parity is not compared, and is counted") {
    Validator v({}, 0, 0);
    auto o = obs(0, 1000.0);
    o.parity_ok = false;
    v.observe(o);
    CHECK(v.counters().parity_errors == 1);
    CHECK(v.ratio() == 0.0);  // the garbage value never reached the ratio
    CHECK((v.reasons() & kParity) != 0);
}

TEST_CASE("staleness: no sample within stale_factor * max interval (+ allowance) fails the parameter") {
    ValidationSettings s;
    s.stale_factor = 2.0;
    Validator v(s, 0.025, 0.050, 0.010);  // stale after 2 * 50 ms + 10 ms
    v.observe(obs(1.000, 0));
    CHECK_FALSE(v.tick(1.105));
    auto t = v.tick(1.111);
    REQUIRE(t);
    CHECK(t->to == Health::failed);
    CHECK((t->reasons & kStale) != 0);
    CHECK(v.counters().stale_events == 1);
    CHECK_FALSE(v.tick(1.2));  // counted once per gap
    // A stream that never starts is stale too, counted from the first tick.
    Validator never(s, 0.025, 0.050);
    CHECK_FALSE(never.tick(0.0));
    CHECK(never.tick(0.2)->to == Health::failed);
}

TEST_CASE("words faster than the minimum interval are counted") {
    Validator v({}, 0.050, 0.100);
    v.observe(obs(0.000, 0));
    v.observe(obs(0.048, 0));  // within the 10 % tolerance
    v.observe(obs(0.060, 0));  // 12 ms after the last: too fast
    CHECK(v.counters().too_fast == 1);
}

TEST_CASE("frozen: the same raw value too many times in a row") {
    ValidationSettings s;
    s.frozen_samples = 5;
    Validator v(s, 0, 0);
    for (int i = 0; i < 4; ++i) {
        auto o = obs(i * 0.1, 0.0);
        o.raw = 42;
        v.observe(o);
    }
    CHECK(v.health() == Health::ok);
    auto o = obs(0.5, 0.0);
    o.raw = 42;
    v.observe(o);
    CHECK((v.reasons() & kFrozen) != 0);
    CHECK(v.health() == Health::suspect);
}

TEST_CASE("bias estimation learns the sensor's constant error while healthy, and only then") {
    CorrectionSettings c;
    c.bias_tau_s = 10;
    BiasEstimator b(c);
    for (int i = 0; i < 2000; ++i) b.learn(2.0 + ((i % 2) ? 0.1 : -0.1), 0.01, Health::ok, 0.05);
    CHECK(b.bias() == doctest::Approx(2.0).epsilon(0.01));
    CHECK(b.corrected(12.0) == doctest::Approx(10.0).epsilon(0.01));
    b.learn(500.0, 0.01, Health::failed, 0.05);  // a failed sensor teaches nothing
    b.learn(500.0, 3.0, Health::ok, 0.05);       // nor does an inconsistent sample
    CHECK(b.bias() == doctest::Approx(2.0).epsilon(0.01));
    CorrectionSettings off;
    off.remove_bias = false;
    BiasEstimator none(off);
    none.learn(2.0, 0.0, Health::ok, 0.1);
    CHECK(none.corrected(12.0) == 12.0);
}

TEST_CASE("reasons read as text") {
    CHECK(reasons_text(0).empty());
    CHECK(reasons_text(kResidual | kStale) == "residual+stale");
}
