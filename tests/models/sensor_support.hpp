#pragma once
// Test helpers: a steady truth state and Monte-Carlo statistics.
#include <cmath>
#include <vector>

#include "models/truth/flight_profile.hpp"
#include "models/truth/truth_state.hpp"
#include "models/truth/wgs84.hpp"

namespace test_support {

inline hilgate::models::TruthState steady(double lat_deg = 50.4, double lon_deg = 30.45,
                                          double height_m = 1000.0, double pressure_altitude_m = -1.0) {
    using namespace hilgate::models;
    TruthState s;
    s.lat_rad = lat_deg * wgs84::kDeg;
    s.lon_rad = lon_deg * wgs84::kDeg;
    s.height_m = height_m;
    s.utc_s = 1782900000.0;
    s.heading_rad = 0.3;
    s.v_north_mps = 0.0;
    complete_truth(s, {});
    if (pressure_altitude_m >= 0.0) {
        s.pressure_altitude_m = pressure_altitude_m;
    }
    return s;
}

inline double variance(const std::vector<double>& x) {
    double m = 0.0;
    for (double v : x) m += v;
    m /= static_cast<double>(x.size());
    double s = 0.0;
    for (double v : x) s += (v - m) * (v - m);
    return s / static_cast<double>(x.size() - 1);
}

inline double mean_square(const std::vector<double>& x) {
    double s = 0.0;
    for (double v : x) s += v * v;
    return s / static_cast<double>(x.size());
}

}  // namespace test_support
