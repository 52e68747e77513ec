// Truth: WGS-84, ISA and airspeeds against published values; the flight profile against kinematics.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <vector>

#include "models/truth/atmosphere.hpp"
#include "models/truth/csv_truth.hpp"
#include "models/truth/flight_profile.hpp"
#include "models/truth/memo.hpp"
#include "models/truth/wgs84.hpp"

using namespace hilgate::models;
using namespace hilgate::models::wgs84;

TEST_CASE("WGS-84: ECEF of reference points and round trip") {
    auto e = ecef_from_geodetic({0, 0, 0});
    CHECK(e[0] == doctest::Approx(6378137.0));
    auto pole = ecef_from_geodetic({kPi / 2, 0, 0});
    CHECK(pole[2] == doctest::Approx(6356752.314245).epsilon(1e-12));
    CHECK(meridian_radius_m(0) == doctest::Approx(kSemiMajorAxis_m * (1 - kEccentricity2)));
    CHECK(prime_vertical_radius_m(0) == doctest::Approx(kSemiMajorAxis_m));
    for (double lat : {-89.0, -45.0, 0.0, 12.3, 50.4, 88.0})
        for (double h : {-100.0, 0.0, 11000.0, 20200e3}) {
            const Geodetic g{lat * kDeg, 30.4 * kDeg, h};
            const auto back = geodetic_from_ecef(ecef_from_geodetic(g));
            CHECK(back.lat_rad == doctest::Approx(g.lat_rad).epsilon(1e-12));
            CHECK(std::abs(back.height_m - h) < 1e-3);
        }
    // Normal gravity: 9.780 at the equator, 9.832 at the pole.
    CHECK(normal_gravity_mps2(0, 0) == doctest::Approx(9.7803253359));
    CHECK(normal_gravity_mps2(kPi / 2, 0) == doctest::Approx(9.8321849378).epsilon(1e-9));
}

TEST_CASE("local NED and great circle") {
    const Geodetic o{50 * kDeg, 30 * kDeg, 0};
    const Geodetic north{50 * kDeg + 1000.0 / meridian_radius_m(50 * kDeg), 30 * kDeg, 0};
    const auto ned = ned_between(o, north);
    CHECK(ned[0] == doctest::Approx(1000.0).epsilon(1e-6));
    CHECK(std::abs(ned[1]) < 1e-6);
    CHECK(great_circle_distance_m(0, 0, 0, kDeg) ==
          doctest::Approx(2 * kPi * kMeanRadius_m / 360).epsilon(1e-12));
    CHECK(great_circle_course_rad(0, 0, 0, kDeg) == doctest::Approx(kPi / 2));
    // Orthodromic course from 50N 0E to 50N 10E starts north of east.
    CHECK(great_circle_course_rad(50 * kDeg, 0, 50 * kDeg, 10 * kDeg) / kDeg ==
          doctest::Approx(86.17).epsilon(1e-3));
}

TEST_CASE("ISA table values (ICAO Doc 7488)") {
    CHECK(isa::pressure_pa(0) == doctest::Approx(101325.0));
    CHECK(isa::pressure_pa(5000) == doctest::Approx(54019.9).epsilon(1e-5));
    CHECK(isa::pressure_pa(11000) == doctest::Approx(22632.1).epsilon(1e-5));
    CHECK(isa::pressure_pa(20000) == doctest::Approx(5474.89).epsilon(1e-5));
    CHECK(isa::temperature_k(5000) == doctest::Approx(255.65));
    CHECK(isa::temperature_k(15000) == doctest::Approx(216.65));
    CHECK(isa::speed_of_sound_mps(288.15) == doctest::Approx(340.294).epsilon(1e-5));
    CHECK(isa::density_kgpm3(101325, 288.15) == doctest::Approx(1.225).epsilon(1e-4));
    for (double h : {-500.0, 0.0, 3000.0, 11000.0, 15000.0, 25000.0})
        CHECK(isa::pressure_altitude_m(isa::pressure_pa(h)) == doctest::Approx(h).epsilon(1e-9));
}

TEST_CASE("airspeeds: CAS = TAS at sea level, incompressible limit, altitude") {
    CHECK(isa::cas_from_tas_mps(100.0, 101325, 288.15) == doctest::Approx(100.0).epsilon(1e-9));
    // qc -> 1/2 rho V^2 (1 + M^2/4) at low Mach.
    const double v = 50.0, m = v / 340.294;
    CHECK(isa::impact_pressure_from_cas_pa(v) ==
          doctest::Approx(0.5 * 1.225 * v * v * (1 + m * m / 4)).epsilon(2e-4));
    const double p = isa::pressure_pa(10000), t = isa::temperature_k(10000);
    const double cas = isa::cas_from_tas_mps(250.0, p, t);
    CHECK(cas < 250.0);
    CHECK(isa::tas_from_cas_mps(cas, p, t) == doctest::Approx(250.0).epsilon(1e-10));
    // Mach 0.8 at 10 km: 0.8 * a(223.25 K) = 239.6 m/s TAS.
    CHECK(isa::mach_from_impact_pressure(isa::impact_pressure_from_mach_pa(0.8, p), p) ==
          doctest::Approx(0.8));
}

TEST_CASE("demo flight profile: about 10 minutes airborne, turns, terrain clearance") {
    FlightProfile demo = FlightProfile::demo();
    double airborne = 0.0, max_h = 0.0, min_agl = 1e9;
    TruthState prev = demo.at(0.0);
    CHECK(prev.ground_speed_mps == doctest::Approx(0.0));
    CHECK(prev.specific_force_z_mps2 ==
          doctest::Approx(-normal_gravity_mps2(prev.lat_rad, prev.height_m)).epsilon(1e-6));
    for (double t = 0.5; t <= demo.duration_s(); t += 0.5) {
        const TruthState s = demo.at(t);
        if (s.height_above_terrain_m > 1.0) airborne += 0.5;
        if (t > 120.0) min_agl = std::min(min_agl, s.height_above_terrain_m);  // after the take-off
        max_h = std::max(max_h, s.height_m - 179.0);
        // Velocity is the derivative of position (within the node integration).
        const auto d =
            ned_between({prev.lat_rad, prev.lon_rad, prev.height_m}, {s.lat_rad, s.lon_rad, s.height_m});
        CHECK(std::abs(d[0] / 0.5 - 0.5 * (prev.v_north_mps + s.v_north_mps)) <
              0.05 + 0.005 * s.ground_speed_mps);
        CHECK(std::abs(d[1] / 0.5 - 0.5 * (prev.v_east_mps + s.v_east_mps)) <
              0.05 + 0.005 * s.ground_speed_mps);
        prev = s;
    }
    CHECK(airborne / 60.0 == doctest::Approx(10.5).epsilon(0.1));
    CHECK(max_h > 1000.0);
    CHECK(min_agl > 30.0);
    // +90 then -180 from 262 deg.
    CHECK(demo.at(demo.duration_s()).heading_rad / kDeg == doctest::Approx(172.0).epsilon(1e-6));
}

TEST_CASE("coordinated turn: bank = atan(V psi_dot / g), body yaw rate carries the turn") {
    FlightProfile demo = FlightProfile::demo();
    const auto& segs = demo.segments();
    double t = 0.0;
    for (std::size_t i = 0; i < 3; ++i) t += segs[i].duration_s;
    const TruthState s = demo.at(t + segs[3].duration_s / 2);  // middle of the first turn
    CHECK(s.roll_rad / kDeg == doctest::Approx(25.0).epsilon(1e-3));
    CHECK(s.heading_rate_radps * s.tas_mps == doctest::Approx(9.80665 * std::tan(25 * kDeg)).epsilon(1e-3));
    CHECK(std::hypot(s.pitch_rate_radps, s.yaw_rate_radps) ==
          doctest::Approx(s.heading_rate_radps * std::cos(s.pitch_rad)).epsilon(1e-3));
}

TEST_CASE("wraps: the inline paths within a turn give the fmod path's bits") {
    std::vector<double> angles{-0.0, 0.0, -1e-300, 1e-300, -2.0 * kPi, 2.0 * kPi, 4.0 * kPi, -4.0 * kPi};
    for (double a : {2.0 * kPi, 4.0 * kPi, -2.0 * kPi}) {
        angles.push_back(std::nextafter(a, 0.0));
        angles.push_back(std::nextafter(a, 1e9));
        angles.push_back(std::nextafter(a, -1e9));
    }
    for (int i = 0; i <= 20000; ++i) angles.push_back(-3.0 * kPi + 8.0 * kPi * i / 20000.0);
    for (double a : angles) {
        const double w = wrap_two_pi(a), f = detail::wrap_two_pi_far(a);
        CHECK(std::memcmp(&w, &f, sizeof w) == 0);
        const double d = a / kPi * 180.0;
        const double wd = wrap_360(d), fd = detail::wrap_360_far(d);
        CHECK(std::memcmp(&wd, &fd, sizeof wd) == 0);
    }
    CHECK(wrap_two_pi(-1e-300) == 0.0);  // rounds up to 2 pi: the guard keeps [0, 2 pi)
}

TEST_CASE("memos return the function's own bits, telling -0.0 from +0.0") {
    SinCosMemo sc;
    sc.update(-0.0);  // the initial key is +0.0: a stale hit would return +0.0
    CHECK(std::signbit(sc.sin()));
    CHECK(sc.cos() == 1.0);
    Memo2<atan2_rad> at2;
    CHECK(at2(0.0, -1.0) == doctest::Approx(kPi));
    CHECK(at2(-0.0, -1.0) == doctest::Approx(-kPi));
    Memo<atan_rad> at;
    for (double x : {0.3, 0.3, -2.0, -2.0, 0.3}) CHECK(at(x) == std::atan(x));
    for (double a : {1.0, 1.0, 2.5, 1.0, -7.0, -7.0}) {
        sc.update(a);
        CHECK(sc.sin() == std::sin(a));
        CHECK(sc.cos() == std::cos(a));
    }
}

TEST_CASE("flight profile: stepped states equal fresh profiles' states bit for bit (memos are exact)") {
    FlightProfile stepped = FlightProfile::demo();
    int compared = 0, differing = 0;
    for (double t = 0.0; t < 900.0; t += 0.01) {
        const TruthState s = stepped.at(t);
        // Every 7.3 s, through straight, climbing and turning segments: a profile that never saw t - dt.
        if (std::fmod(t, 7.3) >= 0.01) continue;
        FlightProfile fresh = FlightProfile::demo();
        const TruthState f = fresh.at(t);
        differing += std::memcmp(&s, &f, sizeof s) != 0;
        ++compared;
    }
    CHECK(compared > 100);
    CHECK(differing == 0);
}

TEST_CASE("CSV truth: interpolation and derived velocity") {
    std::stringstream csv;
    csv.precision(17);
    csv << "t_s,latitude_deg,longitude_deg,height_m\n";
    const double dlat =
        100.0 / meridian_radius_m(50 * kDeg + 0) / kDeg;  // ~100 m north per second... at h=1000
    for (int k = 0; k <= 10; ++k) csv << k << ',' << 50.0 + k * dlat << ",30.0," << 1000 << '\n';
    CsvTruth truth(csv, "test.csv");
    CHECK(truth.rows() == 11);
    const TruthState s = truth.at(4.5);
    CHECK(s.lat_rad / kDeg == doctest::Approx(50.0 + 4.5 * dlat).epsilon(1e-12));
    CHECK(s.v_north_mps ==
          doctest::Approx(100.0 * (meridian_radius_m(50 * kDeg) + 1000) / meridian_radius_m(50 * kDeg))
              .epsilon(1e-3));
    CHECK(wgs84::wrap_pi(s.heading_rad) == doctest::Approx(0.0).scale(1.0));
    CHECK(s.pressure_altitude_m == doctest::Approx(isa::geopotential_m(1000)).epsilon(1e-9));

    std::stringstream bad("t_s,latitude_deg\n0,1\n");
    CHECK_THROWS_WITH_AS(CsvTruth(bad, "bad.csv"), doctest::Contains("bad.csv:1: missing column"),
                         std::runtime_error);
}
