#pragma once
// Internal: line-of-sight geometry between the aircraft and ground sites or another aircraft.
#include <cmath>

#include "models/truth/truth_state.hpp"
#include "models/truth/wgs84.hpp"

namespace hilgate::models::detail {

struct Sight {
    double range_m;       // slant range
    double azimuth_rad;   // from north, clockwise, as seen from `from`
    double elevation_rad; // above the local horizontal of `from`
    double horizontal_m;  // horizontal component of the range
};

inline Sight sight(const wgs84::Geodetic& from, const wgs84::Geodetic& to) {
    const auto ned = wgs84::ned_between(from, to);
    const double horizontal = std::hypot(ned[0], ned[1]);
    return {std::sqrt(horizontal * horizontal + ned[2] * ned[2]), wgs84::wrap_two_pi(std::atan2(ned[1], ned[0])),
            std::atan2(-ned[2], horizontal), horizontal};
}

inline wgs84::Geodetic own_position(const TruthState& s) { return {s.lat_rad, s.lon_rad, s.height_m}; }

// Radio line of sight over a 4/3 Earth: 4.12 km * (sqrt(h1) + sqrt(h2)), heights in metres above terrain.
inline double radio_horizon_m(double h1_m, double h2_m) {
    return 4120.0 * (std::sqrt(std::max(0.0, h1_m)) + std::sqrt(std::max(0.0, h2_m)));
}

}  // namespace hilgate::models::detail
