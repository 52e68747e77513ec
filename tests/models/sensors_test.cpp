// Sensor models against the seed's physics: Schuler period, link dynamics, sigma formulas, spherical
// astronomy.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "models/sensors/astro.hpp"
#include "models/sensors/heading.hpp"
#include "models/sensors/sensor_model.hpp"
#include "models/truth/atmosphere.hpp"
#include "sensor_support.hpp"

using namespace hilgate::models;
using test_support::steady;
using wgs84::kDeg;

namespace {
Params zero_errors(std::string_view type) {
    Params p;
    for (const auto& info : find_sensor_type(type)->params) {
        const std::string_view n = info.name;
        if (n.find("sigma") != n.npos || n.find("percent") != n.npos) p[std::string(n)] = 0.0;
    }
    return p;
}
}  // namespace

TEST_CASE("INS full model: the free error oscillation has the 84.4 min Schuler period") {
    Params p = zero_errors("ins");
    p["initial_velocity_sigma_mps"] = 1.0;  // only an initial velocity error excites the loop
    auto ins = make_sensor("ins", p, 11);
    const TruthState s = steady(50.4, 30.45, 0.0);
    const double dt = 1.0;
    double prev = 0.0, first = -1.0, last = -1.0;
    int crossings = 0;
    for (int k = 0; k < 3 * 5200; ++k) {
        TruthState now = s;
        now.t_s = k * dt;
        ins->step(now, dt);
        const double err = ins->realisation(2) - now.v_north_mps;
        if (k > 0 && ((prev < 0) != (err < 0))) {
            const double tc = (k - 1) * dt + dt * prev / (prev - err);  // linear interpolation of the zero
            if (first < 0) first = tc;
            last = tc;
            ++crossings;
        }
        prev = err;
    }
    REQUIRE(crossings >= 4);
    const double period_min = 2.0 * (last - first) / (crossings - 1) / 60.0;
    CHECK(period_min == doctest::Approx(84.4).epsilon(0.003));
    const double r =
        std::sqrt(wgs84::meridian_radius_m(s.lat_rad) * wgs84::prime_vertical_radius_m(s.lat_rad));
    CHECK(period_min * 60.0 ==
          doctest::Approx(2 * wgs84::kPi * std::sqrt(r / wgs84::normal_gravity_mps2(s.lat_rad, 0)))
              .epsilon(1e-4));
}

TEST_CASE("INS full model: accelerometer error gives the Schuler position error Δa/ν² (1 − cos νt)") {
    Params p = zero_errors("ins");
    p["accel_bias_sigma_mps2"] = 1e-3;
    const TruthState s = steady(50.4, 30.45, 0.0);
    const double r =
        std::sqrt(wgs84::meridian_radius_m(s.lat_rad) * wgs84::prime_vertical_radius_m(s.lat_rad));
    const double nu = std::sqrt(wgs84::normal_gravity_mps2(s.lat_rad, 0) / r);
    std::vector<double> errors;
    for (int seed = 0; seed < 4000; ++seed) {
        auto ins = make_sensor("ins", p, 500 + static_cast<std::uint64_t>(seed));
        for (int k = 0; k <= 20; ++k) ins->step(s, k == 0 ? 0.0 : 60.0);
        errors.push_back((ins->realisation(0) - ins->reference(0).expected) * kDeg *
                         wgs84::meridian_radius_m(s.lat_rad));
    }
    const double t = 1200.0;
    const double expect = 1e-3 / (nu * nu) * (1 - std::cos(nu * t));
    CHECK(std::sqrt(test_support::mean_square(errors)) == doctest::Approx(expect).epsilon(0.05));
    auto ins = make_sensor("ins", p, 1);
    for (int k = 0; k <= 20; ++k) ins->step(s, k == 0 ? 0.0 : 60.0);
    CHECK(ins->reference(0).sigma * kDeg * wgs84::meridian_radius_m(s.lat_rad) ==
          doctest::Approx(expect).epsilon(1e-3));
}

TEST_CASE("INS simplified model: constants per estimation interval with the configured sigma") {
    Params p;
    p["simplified"] = 1;
    p["interval_s"] = 10;
    p["heading_sigma_deg"] = 0.2;
    auto ins = make_sensor("ins", p, 3);
    const TruthState s = steady();
    ins->step(s, 0.1);
    const double first = ins->realisation(2);
    for (int k = 0; k < 50; ++k) ins->step(s, 0.1);
    CHECK(ins->realisation(2) == first);
    for (int k = 0; k < 60; ++k) ins->step(s, 0.1);
    CHECK(ins->realisation(2) != first);
    std::vector<double> e;
    for (int seed = 0; seed < 20000; ++seed) {
        auto m = make_sensor("ins", p, 77 + static_cast<std::uint64_t>(seed));
        m->step(s, 0.1);
        e.push_back(wgs84::wrap_180(m->realisation(2) - m->reference(2).expected));
    }
    CHECK(std::sqrt(test_support::mean_square(e)) == doctest::Approx(0.2).epsilon(0.05));
}

TEST_CASE("heading: the cardan formula at known angles") {
    CHECK(heading::cardan_error_rad(0.0, 30 * kDeg) == doctest::Approx(0.0));
    CHECK(heading::cardan_error_rad(90 * kDeg, 30 * kDeg) == doctest::Approx(0.0).scale(1.0));
    // arctan(tan 45 cos 30) - 45 = 40.8934 - 45.
    CHECK(heading::cardan_error_rad(45 * kDeg, 30 * kDeg) / kDeg == doctest::Approx(-4.1066).epsilon(1e-4));
    CHECK(heading::cardan_error_rad(135 * kDeg, 30 * kDeg) / kDeg == doctest::Approx(4.1066).epsilon(1e-4));
    CHECK(heading::cardan_error_rad(60 * kDeg, 60 * kDeg) / kDeg ==
          doctest::Approx(std::atan(std::sqrt(3.0) * 0.5) / kDeg - 60).epsilon(1e-9));
}

TEST_CASE("heading, gyro semi-compass: Earth-rate methodical error Ω_E (sin φ − sin φ_c) t") {
    Params p = zero_errors("heading");
    p["compensator_latitude_deg"] = 45.0;
    auto gpk = make_sensor("heading", p, 1);
    TruthState s = steady(50.4);
    for (int k = 0; k <= 3600; ++k) gpk->step(s, 1.0);
    const double expect =
        wgs84::kEarthRate_radps * (std::sin(50.4 * kDeg) - std::sin(45 * kDeg)) * 3600.0 / kDeg;
    CHECK(wgs84::wrap_180(gpk->realisation(0) - s.heading_rad / kDeg) ==
          doctest::Approx(expect).epsilon(1e-6));
    CHECK(gpk->reference(0).expected == doctest::Approx(gpk->realisation(0)));
}

TEST_CASE("heading, gyro-magnetic: slaved to magnetic heading with its residual deviation") {
    Params p = zero_errors("heading");
    p["magnetic"] = 1;
    p["magnetic_bias_sigma_deg"] = 2.0;
    std::vector<double> e;
    for (int seed = 0; seed < 2000; ++seed) {
        auto gmk = make_sensor("heading", p, 40 + static_cast<std::uint64_t>(seed));
        TruthState s = steady(50.4);
        s.magnetic_variation_rad = 8 * kDeg;
        complete_truth(s, {});
        for (int k = 0; k <= 1500; ++k) gmk->step(s, 1.0);  // 15 correction times: settled
        e.push_back(wgs84::wrap_180(gmk->realisation(0) - s.magnetic_heading_rad / kDeg));
    }
    CHECK(std::sqrt(test_support::mean_square(e)) == doctest::Approx(2.0).epsilon(0.05));
}

TEST_CASE("air data: H_a and V_pr channels show the configured omega and zeta in a step") {
    Params p = zero_errors("air_data");
    p["altitude_omega_radps"] = 12.0;
    p["altitude_zeta"] = 0.72;
    auto adc = make_sensor("air_data", p, 1);
    TruthState s = steady(50.4, 30.45, 1000.0);
    const double dt = 1e-4;
    adc->step(s, dt);
    const double h0 = s.pressure_altitude_m;
    s.pressure_altitude_m += 100.0;
    double peak = 0.0, t_peak = 0.0;
    for (int k = 1; k < 20000; ++k) {
        adc->step(s, dt);
        const double y = (adc->realisation(0) - h0) / 100.0;
        CHECK(adc->reference(0).expected ==
              doctest::Approx(adc->realisation(0)));  // no errors: ref = realisation
        if (y > peak) peak = y, t_peak = k * dt;
    }
    const double l = std::log(peak - 1.0);
    const double zeta = -l / std::sqrt(M_PI * M_PI + l * l);
    CHECK(zeta == doctest::Approx(0.72).epsilon(0.02));
    CHECK(M_PI / (t_peak * std::sqrt(1 - zeta * zeta)) == doctest::Approx(12.0).epsilon(0.02));
}

TEST_CASE("barometric altimeter: 63 % at T_bv, and sigma_H = sigma_H0 + a H_a + b H_a^2 by Monte Carlo") {
    Params p = zero_errors("baro_altimeter");
    p["time_constant_s"] = 2.0;
    p["time_constant_pressure_exponent"] = 0.0;
    auto baro = make_sensor("baro_altimeter", p, 1);
    TruthState s = steady(50.4, 30.45, 0.0);
    baro->step(s, 0.01);
    const double start = baro->realisation(0);
    s.pressure_altitude_m += 50.0;
    for (int k = 0; k < 200; ++k) baro->step(s, 0.01);
    CHECK((baro->realisation(0) - start) / 50.0 == doctest::Approx(1 - std::exp(-1.0)).epsilon(1e-9));

    Params q = zero_errors("baro_altimeter");
    q["sigma_h0_m"] = 3.0;
    q["sigma_a_m_per_km"] = 1.0;
    q["sigma_b_m_per_km2"] = 0.1;
    for (double h_km : {0.0, 5.0, 10.0}) {
        std::vector<double> e;
        for (int seed = 0; seed < 40; ++seed) {
            auto m = make_sensor("baro_altimeter", q, 1000 + static_cast<std::uint64_t>(seed));
            TruthState t = steady(50.4, 30.45, 0.0);
            t.pressure_altitude_m = h_km * 1000.0;
            t.static_pressure_pa = isa::pressure_pa(t.pressure_altitude_m);
            for (int k = 0; k < 6000; ++k) {
                m->step(t, 0.05);
                if (k > 200 && k % 10 == 0) e.push_back(m->realisation(0) - m->reference(0).expected);
            }
        }
        const double sigma = 3.0 + 1.0 * h_km + 0.1 * h_km * h_km;
        CHECK(std::sqrt(test_support::mean_square(e)) == doctest::Approx(sigma).epsilon(0.05));
    }
}

TEST_CASE("reference sigma matches Monte-Carlo spread (short-range nav, radar percent errors, Doppler)") {
    struct Case {
        const char* type;
        std::size_t output;
    };
    for (const Case c : {Case{"short_range_nav", 0}, Case{"short_range_nav", 1}, Case{"radar", 0},
                         Case{"doppler", 0}, Case{"doppler", 1}, Case{"radio_altimeter", 0}}) {
        std::vector<double> e;
        double sigma = 0.0;
        for (int seed = 0; seed < 3000; ++seed) {
            auto m = make_sensor(c.type, {}, 10 + static_cast<std::uint64_t>(seed));
            TruthState s = steady(50.6, 30.7, 1000.0);
            s.v_north_mps = 120.0;
            s.v_east_mps = 20.0;
            s.heading_rad = 0.1;
            s.terrain_height_m = 300.0;
            complete_truth(s, {});
            for (int k = 0; k < 100; ++k) m->step(s, 0.1);
            const double d = m->realisation(c.output) - m->reference(c.output).expected;
            e.push_back(m->outputs()[c.output].unit == "deg" ? wgs84::wrap_180(d) : d);
            sigma = m->reference(c.output).sigma;
        }
        INFO(c.type << " output " << c.output);
        CHECK(std::sqrt(test_support::mean_square(e)) == doctest::Approx(sigma).epsilon(0.05));
    }
}

TEST_CASE("hyperbolic nav: the range difference is the difference of the great-circle distances") {
    Params p = zero_errors("hyperbolic_nav");
    p["time_constant_s"] = 0.0;  // pass-through: the output is the geometry itself
    const double lat1 = 51.5 * kDeg, lon1 = 24.0 * kDeg, lat2 = 50.0 * kDeg, lon2 = 36.2 * kDeg;
    for (auto [lat, lon] : {std::pair{50.4, 30.45}, std::pair{51.5, 24.0}, std::pair{45.0, 40.0},
                            std::pair{50.0, 36.2001}, std::pair{-10.0, 120.0}}) {
        auto m = make_sensor("hyperbolic_nav", p, 1);
        const TruthState s = steady(lat, lon, 3000.0);
        m->step(s, 0.1);
        const double d1 = wgs84::great_circle_distance_m(lat1, lon1, s.lat_rad, s.lon_rad);
        const double d2 = wgs84::great_circle_distance_m(lat2, lon2, s.lat_rad, s.lon_rad);
        INFO(lat << " " << lon);
        CHECK(std::abs(m->realisation(0) - (d1 - d2)) < 1e-6);
        CHECK(m->available(0) == (d1 <= 2e6 && d2 <= 2e6));
    }
}

TEST_CASE("astro: azimuth error coefficients equal finite differences of the exact spherical formulas") {
    const double gmst = astro::gmst_rad(1782900000.0);
    for (const auto& star : astro::bright_stars()) {
        const double lat = 50.4 * kDeg, lon = 30.45 * kDeg, ra = star.ra_deg * kDeg,
                     dec = star.dec_deg * kDeg;
        const auto hz = astro::horizontal(lat, lon, gmst, ra, dec);
        if (hz.altitude_rad < 5 * kDeg || hz.altitude_rad > 80 * kDeg) continue;
        const double e = 1e-6;
        const double d_lon = wgs84::wrap_pi(astro::horizontal(lat, lon + e, gmst, ra, dec).azimuth_rad -
                                            astro::horizontal(lat, lon - e, gmst, ra, dec).azimuth_rad) /
                             (2 * e);
        const double d_lat = wgs84::wrap_pi(astro::horizontal(lat + e, lon, gmst, ra, dec).azimuth_rad -
                                            astro::horizontal(lat - e, lon, gmst, ra, dec).azimuth_rad) /
                             (2 * e);
        const auto k = astro::azimuth_sensitivity(lat, hz.azimuth_rad, hz.altitude_rad);
        INFO(star.name);
        CHECK(k.per_lon == doctest::Approx(d_lon).epsilon(1e-6));
        CHECK(k.per_lat == doctest::Approx(d_lat).epsilon(1e-6));
        const double h_lat = (astro::horizontal(lat + e, lon, gmst, ra, dec).altitude_rad -
                              astro::horizontal(lat - e, lon, gmst, ra, dec).altitude_rad) /
                             (2 * e);
        const double h_lon = (astro::horizontal(lat, lon + e, gmst, ra, dec).altitude_rad -
                              astro::horizontal(lat, lon - e, gmst, ra, dec).altitude_rad) /
                             (2 * e);
        const auto g = astro::altitude_gradient(lat, hz.azimuth_rad);
        CHECK(g.per_lat == doctest::Approx(h_lat).epsilon(1e-6));
        CHECK(g.per_lon == doctest::Approx(h_lon).epsilon(1e-6));
    }
}

TEST_CASE("astro: GMST at J2000.0 and one sidereal day") {
    CHECK(astro::gmst_rad(946728000.0) / kDeg == doctest::Approx(280.46061837));
    const double day = 86164.0905;  // a sidereal day brings GMST back
    CHECK(wgs84::wrap_pi(astro::gmst_rad(1.7e9 + day) - astro::gmst_rad(1.7e9)) ==
          doctest::Approx(0.0).scale(1.0));
}

TEST_CASE("astro-orientator: Newton recovers the position; error grows as A2 - A1 leaves 90 deg") {
    const double gmst = 1.234, lat = 48.0 * kDeg, lon = 25.0 * kDeg;
    // Two synthetic stars chosen by their azimuths seen from (lat, lon).
    auto star_at = [&](double az, double alt, double& ra, double& dec) {
        dec = std::asin(std::sin(lat) * std::sin(alt) + std::cos(lat) * std::cos(alt) * std::cos(az));
        const double t =
            std::atan2(-std::sin(az) * std::cos(alt),
                       std::cos(lat) * std::sin(alt) - std::sin(lat) * std::cos(alt) * std::cos(az));
        ra = gmst + lon - t;
    };
    auto fix_sigma = [&](double a1, double a2, double sigma_h) {
        double ra1, dec1, ra2, dec2;
        star_at(a1, 40 * kDeg, ra1, dec1);
        star_at(a2, 40 * kDeg, ra2, dec2);
        const auto f =
            astro::two_star_fix(40 * kDeg, ra1, dec1, 40 * kDeg, ra2, dec2, gmst, lat + 0.01, lon - 0.01);
        CHECK(f.converged);
        CHECK(f.lat_rad == doctest::Approx(lat).epsilon(1e-12));
        CHECK(f.lon_rad == doctest::Approx(lon).epsilon(1e-12));
        // Spread of the fix for altitude errors, by finite perturbation.
        const auto f1 =
            astro::two_star_fix(40 * kDeg + sigma_h, ra1, dec1, 40 * kDeg, ra2, dec2, gmst, lat, lon);
        const auto f2 =
            astro::two_star_fix(40 * kDeg, ra1, dec1, 40 * kDeg + sigma_h, ra2, dec2, gmst, lat, lon);
        return std::hypot(std::hypot(f1.lat_rad - lat, f2.lat_rad - lat),
                          std::hypot((f1.lon_rad - lon) * std::cos(lat), (f2.lon_rad - lon) * std::cos(lat)));
    };
    const double at90 = fix_sigma(30 * kDeg, 120 * kDeg, 1e-5);
    const double at30 = fix_sigma(30 * kDeg, 60 * kDeg, 1e-5);
    // Radial error ~ sigma_h * sqrt(2) / |sin(A2 - A1)|.
    CHECK(at90 == doctest::Approx(1e-5 * std::sqrt(2.0)).epsilon(1e-3));
    CHECK(at30 / at90 == doctest::Approx(1.0 / std::sin(30 * kDeg)).epsilon(1e-3));
}

TEST_CASE("astrocompass: error sigma = sqrt((dA/dl sl)^2 + (dA/dphi sphi)^2 + (tan h s_tilt)^2 + s_n^2)") {
    std::vector<double> e;
    double sigma = 0.0;
    for (int seed = 0; seed < 4000; ++seed) {
        auto m =
            make_sensor("astro_compass", {{"star", 3}, {"min_altitude_deg", 0}, {"max_altitude_deg", 90}},
                        300 + static_cast<std::uint64_t>(seed));
        TruthState s = steady();
        s.utc_s = 1782900000.0 + 12 * 3600;  // night at Kyiv
        m->step(s, 0.1);
        REQUIRE(m->available(0));
        e.push_back(wgs84::wrap_180(m->realisation(0) - m->reference(0).expected));
        sigma = m->reference(0).sigma;
    }
    CHECK(std::sqrt(test_support::mean_square(e)) == doctest::Approx(sigma).epsilon(0.05));
}

TEST_CASE("make_sensor names an unknown type or parameter") {
    CHECK_THROWS_WITH_AS(make_sensor("sextant", {}, 1), doctest::Contains("unknown sensor type 'sextant'"),
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(make_sensor("baro_altimeter", {{"colour", 1}}, 1), doctest::Contains("'colour'"),
                         std::invalid_argument);
    for (const auto& t : sensor_types()) {
        CHECK(!t.summary.empty());
        auto m = make_sensor(t.type, {}, 1);
        CHECK(!m->outputs().empty());
    }
}

TEST_CASE("every model is bit-identical for one seed over the demo flight, and differs for another") {
    for (const auto& t : sensor_types()) {
        FlightProfile truth = FlightProfile::demo();
        auto a = make_sensor(t.type, {}, 99), b = make_sensor(t.type, {}, 99),
             c = make_sensor(t.type, {}, 100);
        bool differs = false;
        for (int k = 0; k < 3000; ++k) {
            const TruthState s = truth.at(k * 0.1);
            a->step(s, 0.1);
            b->step(s, 0.1);
            c->step(s, 0.1);
            for (std::size_t i = 0; i < a->outputs().size(); ++i) {
                const double va = a->realisation(i), vb = b->realisation(i);
                REQUIRE(std::memcmp(&va, &vb, sizeof va) == 0);
                differs = differs || va != c->realisation(i);
            }
        }
        INFO(t.type);
        CHECK(differs);
    }
}
