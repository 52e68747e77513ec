// Integrated processing: INS + GNSS Kalman filter and baro + radio altimeter blending on the demo flight.
#include <doctest/doctest.h>

#include <cmath>

#include "models/processing/altitude_blender.hpp"
#include "models/processing/ins_gnss_filter.hpp"
#include "models/sensors/sensor_model.hpp"
#include "models/truth/flight_profile.hpp"

using namespace hilgate::models;
using wgs84::kDeg;

namespace {
NavSolution nav(const SensorModel& m, bool with_heading) {
    NavSolution n;
    n.lat_deg = m.realisation(m.output_index("latitude_deg"));
    n.lon_deg = m.realisation(m.output_index("longitude_deg"));
    n.v_north_mps = m.realisation(m.output_index("velocity_north_mps"));
    n.v_east_mps = m.realisation(m.output_index("velocity_east_mps"));
    if (with_heading) n.heading_deg = m.realisation(m.output_index("heading_deg"));
    return n;
}
double horizontal_error_m(const NavSolution& n, const TruthState& s) {
    const double dn = (n.lat_deg * kDeg - s.lat_rad) * wgs84::meridian_radius_m(s.lat_rad);
    const double de =
        (n.lon_deg * kDeg - s.lon_rad) * wgs84::prime_vertical_radius_m(s.lat_rad) * std::cos(s.lat_rad);
    return std::hypot(dn, de);
}
}  // namespace

TEST_CASE("INS + GNSS filter: corrected INS beats both inputs' error budgets and stays consistent") {
    FlightProfile truth = FlightProfile::demo();
    auto ins = make_sensor("ins", {{"accel_bias_sigma_mps2", 2e-3}, {"initial_position_sigma_m", 200}}, 5);
    auto gnss = make_sensor("gnss", {}, 6);
    InsGnssFilter filter;
    double nis_sum = 0.0;
    int updates = 0;
    double raw = 0.0, corrected = 0.0;
    const double dt = 0.1;
    for (int k = 0; k * dt <= truth.duration_s(); ++k) {
        const TruthState s = truth.at(k * dt);
        ins->step(s, dt);
        gnss->step(s, dt);
        filter.propagate(dt, s.a_north_mps2, s.a_east_mps2, s.lat_rad, s.height_m);
        if (k % 10 == 0) {
            // R from the GNSS model's own reference sigmas, converted to metres.
            const double m = wgs84::meridian_radius_m(s.lat_rad) + s.height_m;
            const double n = (wgs84::prime_vertical_radius_m(s.lat_rad) + s.height_m) * std::cos(s.lat_rad);
            const InsGnssFilter::GnssSigma sigma{gnss->reference(0).sigma * kDeg * m,
                                                 gnss->reference(1).sigma * kDeg * n,
                                                 gnss->reference(3).sigma, gnss->reference(4).sigma};
            nis_sum += filter.update(nav(*ins, true), nav(*gnss, false), sigma);
            ++updates;
        }
        if (k * dt > 300.0) {
            raw = std::max(raw, horizontal_error_m(nav(*ins, true), s));
            corrected = std::max(corrected, horizontal_error_m(filter.corrected(nav(*ins, true)), s));
        }
    }
    CHECK(raw > 100.0);
    CHECK(corrected < 15.0);
    // Mean NIS of a consistent filter is the measurement dimension (4); the GNSS errors are correlated, so
    // loose.
    CHECK(nis_sum / updates == doctest::Approx(4.0).epsilon(0.6));
}

TEST_CASE("baro + radio blending: true altitude at low level despite a large baro error") {
    FlightProfile truth = FlightProfile::demo();
    // A wrong altimeter setting (3 hPa) gives a deterministic ~25 m baro error; a good radio altimeter.
    auto baro = make_sensor("baro_altimeter", {{"reference_pressure_pa", 101025.0}}, 8);
    auto radio = make_sensor("radio_altimeter", {{"bias_percent", 0.2}, {"noise_percent", 0.1}}, 9);
    AltitudeBlenderSettings settings;  // told the sensors' error budgets
    settings.radio_sigma_m = 0.4;
    settings.radio_sigma_percent = 0.3;
    settings.baro_noise_sigma_m = 3.5;
    AltitudeBlender blender(settings);
    double worst = 0.0, baro_err = 0.0;
    const double dt = 0.1;
    for (int k = 0; k * dt <= truth.duration_s(); ++k) {
        const TruthState s = truth.at(k * dt);
        baro->step(s, dt);
        radio->step(s, dt);
        // QNH-style barometric altitude: pressure altitude read from a standard setting, field datum added.
        const double baro_alt = baro->realisation(0) - s.pressure_altitude_m + s.height_m;
        const auto est = blender.update(
            dt, baro_alt, radio->available(0) ? std::optional(radio->realisation(0)) : std::nullopt,
            s.terrain_height_m);
        if (k * dt > 600.0 && s.height_above_terrain_m < 300.0) {
            worst = std::max(worst, std::abs(est.altitude_m - s.height_m));
            baro_err = std::max(baro_err, std::abs(baro_alt - s.height_m));
        }
    }
    CHECK(baro_err > 15.0);
    CHECK(worst < 4.0);
}
