// GNSS: Walker constellation geometry, the seed's pseudorange equations solved exactly, covariance = DOP^2
// sigma^2.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "models/errors/rng.hpp"
#include "models/sensors/gnss.hpp"

using namespace hilgate::models;
using namespace hilgate::models::gnss;

namespace {
const wgs84::Geodetic kHere{50.4 * wgs84::kDeg, 30.45 * wgs84::kDeg, 500.0};

std::vector<Observation> epoch(const Vec3& rx, const Vec3& vr, double bias, double drift, double t) {
    WalkerConstellation c;
    std::array<SatelliteState, 64> sats;
    const std::size_t n = c.at(t, sats);
    std::vector<Observation> obs;
    for (std::size_t i = 0; i < n; ++i) {
        if (elevation_rad(rx, sats[i].position_m) < 10 * wgs84::kDeg) continue;
        Observation o;
        o.position_m = sats[i].position_m;
        o.velocity_mps = sats[i].velocity_mps;
        double range = 0.0, rate = 0.0;
        for (int k = 0; k < 3; ++k) range += std::pow(o.position_m[k] - rx[k], 2);
        range = std::sqrt(range);
        for (int k = 0; k < 3; ++k) rate += (o.position_m[k] - rx[k]) * (o.velocity_mps[k] - vr[k]) / range;
        o.pseudorange_m = range + bias;
        o.pseudorange_rate_mps = rate + drift;
        o.has_rate = true;
        obs.push_back(o);
    }
    return obs;
}
}  // namespace

TEST_CASE("Walker 24/6/1: circular orbits at the GPS radius, period 11 h 58 min, 55 deg inclination") {
    WalkerConstellation c;
    std::array<SatelliteState, 64> s;
    REQUIRE(c.at(1000.0, s) == 24);
    const double n = std::sqrt(wgs84::kGM_m3ps2 / std::pow(c.orbit_radius_m, 3));
    CHECK(2 * wgs84::kPi / n / 3600.0 == doctest::Approx(11.967).epsilon(1e-3));
    for (std::size_t i = 0; i < 24; ++i)
        CHECK(std::hypot(s[i].position_m[0], s[i].position_m[1], s[i].position_m[2]) ==
              doctest::Approx(c.orbit_radius_m));
    double max_z = 0.0;
    for (double t = 0; t < 43200; t += 600) {
        c.at(t, s);
        max_z = std::max(max_z, s[0].position_m[2]);
    }
    CHECK(std::asin(max_z / c.orbit_radius_m) / wgs84::kDeg == doctest::Approx(55.0).epsilon(2e-3));
    // ECEF velocity = inertial velocity - Omega_E x r: finite difference of positions.
    std::array<SatelliteState, 64> a, b;
    c.at(500.0 - 0.5, a);
    c.at(500.0 + 0.5, b);
    c.at(500.0, s);
    for (int k = 0; k < 3; ++k)
        CHECK(b[3].position_m[k] - a[3].position_m[k] == doctest::Approx(s[3].velocity_mps[k]).epsilon(1e-6));
}

TEST_CASE("solve recovers position to 1 mm, clock bias, velocity and drift without noise") {
    const Vec3 rx = wgs84::ecef_from_geodetic(kHere);
    const Vec3 vr{50.0, -120.0, 30.0};
    for (double t : {0.0, 3600.0, 20000.0}) {
        const auto obs = epoch(rx, vr, 1234.5, -2.25, t);
        REQUIRE(obs.size() >= 4);
        const auto sol = solve(obs);
        REQUIRE(sol.has_value());
        CHECK(std::hypot(sol->position_m[0] - rx[0], sol->position_m[1] - rx[1], sol->position_m[2] - rx[2]) <
              1e-3);
        CHECK(std::abs(sol->clock_bias_m - 1234.5) < 1e-3);
        REQUIRE(sol->has_velocity);
        CHECK(std::hypot(sol->velocity_mps[0] - vr[0], sol->velocity_mps[1] - vr[1],
                         sol->velocity_mps[2] - vr[2]) < 1e-6);
        CHECK(sol->clock_drift_mps == doctest::Approx(-2.25).epsilon(1e-9));
        for (std::size_t i = 0; i < sol->count; ++i) CHECK(std::abs(sol->residuals_m[i]) < 1e-3);
        CHECK(sol->gdop * sol->gdop == doctest::Approx(sol->pdop * sol->pdop + sol->tdop * sol->tdop));
        CHECK(sol->pdop * sol->pdop == doctest::Approx(sol->hdop * sol->hdop + sol->vdop * sol->vdop));
    }
}

TEST_CASE("with noise the solution covariance is sigma^2 (H^T H)^-1: PDOP, HDOP, VDOP, TDOP within 5 %") {
    const Vec3 rx = wgs84::ecef_from_geodetic(kHere);
    const auto clean = epoch(rx, {0, 0, 0}, 100.0, 0.0, 7200.0);
    const auto ref = solve(clean);
    REQUIRE(ref.has_value());
    const double sigma = 2.0;
    Rng rng(2024);
    const auto rot = wgs84::ecef_to_ned_rotation(kHere.lat_rad, kHere.lon_rad);
    double s_pos = 0.0, s_h = 0.0, s_v = 0.0, s_t = 0.0;
    const int trials = 20000;
    for (int k = 0; k < trials; ++k) {
        auto obs = clean;
        for (auto& o : obs) o.pseudorange_m += rng.normal(sigma);
        const auto sol = solve(obs);
        REQUIRE(sol.has_value());
        const Vec3 d{sol->position_m[0] - rx[0], sol->position_m[1] - rx[1], sol->position_m[2] - rx[2]};
        s_pos += d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        const double n = rot[0] * d[0] + rot[1] * d[1] + rot[2] * d[2];
        const double e = rot[3] * d[0] + rot[4] * d[1] + rot[5] * d[2];
        const double dn = rot[6] * d[0] + rot[7] * d[1] + rot[8] * d[2];
        s_h += n * n + e * e;
        s_v += dn * dn;
        s_t += std::pow(sol->clock_bias_m - 100.0, 2);
    }
    const double var = sigma * sigma * trials;
    CHECK(s_pos / var == doctest::Approx(ref->pdop * ref->pdop).epsilon(0.05));
    CHECK(s_h / var == doctest::Approx(ref->hdop * ref->hdop).epsilon(0.05));
    CHECK(s_v / var == doctest::Approx(ref->vdop * ref->vdop).epsilon(0.05));
    CHECK(s_t / var == doctest::Approx(ref->tdop * ref->tdop).epsilon(0.05));
}

TEST_CASE("solve reports too few satellites and singular geometry as values") {
    const Vec3 rx = wgs84::ecef_from_geodetic(kHere);
    auto obs = epoch(rx, {0, 0, 0}, 0.0, 0.0, 0.0);
    SolveError err{};
    CHECK(!solve(std::span(obs.data(), 3), &err).has_value());
    CHECK(err == SolveError::too_few_satellites);
    std::vector<Observation> same(5, obs[0]);
    CHECK(!solve(same, &err).has_value());
    CHECK(err == SolveError::singular_geometry);
}

TEST_CASE("Earth-rotation correction: ranges with the Sagnac term are solved only when asked") {
    const Vec3 rx = wgs84::ecef_from_geodetic(kHere);
    auto obs = epoch(rx, {0, 0, 0}, 0.0, 0.0, 100.0);
    for (auto& o : obs) {
        // Range to the satellite rotated by Omega_E * tau (its position at transmission, in the receive
        // frame).
        const double tau = (o.pseudorange_m) / wgs84::kSpeedOfLight_mps;
        const double th = -wgs84::kEarthRate_radps * tau;
        const Vec3 p{o.position_m[0] * std::cos(th) - o.position_m[1] * std::sin(th),
                     o.position_m[0] * std::sin(th) + o.position_m[1] * std::cos(th), o.position_m[2]};
        o.pseudorange_m = std::hypot(p[0] - rx[0], p[1] - rx[1], p[2] - rx[2]);
        o.has_rate = false;
    }
    const auto plain = solve(obs);
    const auto corrected = solve(obs, nullptr, {0, 0, 0}, {true});
    REQUIRE(plain.has_value());
    REQUIRE(corrected.has_value());
    auto err = [&](const Solution& s) {
        return std::hypot(s.position_m[0] - rx[0], s.position_m[1] - rx[1], s.position_m[2] - rx[2]);
    };
    CHECK(err(*plain) > 5.0);
    CHECK(err(*corrected) < 0.05);
}
