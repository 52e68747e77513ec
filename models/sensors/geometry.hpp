#pragma once
// Internal: line-of-sight geometry between the aircraft and ground sites or another aircraft, using the ECEF
// position and NED rotation the truth state carries (computed once per step for all models).
#include <cmath>

#include "models/truth/truth_state.hpp"
#include "models/truth/wgs84.hpp"

namespace hilgate::models::detail {

struct Sight {
    wgs84::Vec3 ned;
    double horizontal_m;
    double range_m;  // slant range
    double azimuth_rad() const {
        return wgs84::wrap_two_pi(std::atan2(ned[1], ned[0]));
    }                                                                           // from north, clockwise
    double elevation_rad() const { return std::atan2(-ned[2], horizontal_m); }  // above the horizontal
};

inline Sight sight_from_ned(const wgs84::Vec3& ned) {
    const double horizontal = std::sqrt(ned[0] * ned[0] + ned[1] * ned[1]);
    return {ned, horizontal, std::sqrt(horizontal * horizontal + ned[2] * ned[2])};
}

inline wgs84::Vec3 rotate(const std::array<double, 9>& m, const wgs84::Vec3& d) {
    return {m[0] * d[0] + m[1] * d[1] + m[2] * d[2], m[3] * d[0] + m[4] * d[1] + m[5] * d[2],
            m[6] * d[0] + m[7] * d[1] + m[8] * d[2]};
}

// A fixed ground site (beacon, landmark) with its ECEF position and NED rotation precomputed.
struct Site {
    wgs84::Geodetic where;
    wgs84::Vec3 ecef;
    std::array<double, 9> rotation;
    explicit Site(const wgs84::Geodetic& g)
        : where(g),
          ecef(wgs84::ecef_from_geodetic(g)),
          rotation(wgs84::ecef_to_ned_rotation(g.lat_rad, g.lon_rad)) {}
};

// The aircraft seen from a site (in the site's NED).
inline Sight sight_from(const Site& site, const TruthState& s) {
    return sight_from_ned(rotate(
        site.rotation, {s.ecef_m[0] - site.ecef[0], s.ecef_m[1] - site.ecef[1], s.ecef_m[2] - site.ecef[2]}));
}

// A point seen from the aircraft (in the aircraft's NED).
inline Sight sight_to(const TruthState& s, const wgs84::Vec3& target) {
    return sight_from_ned(
        rotate(s.ecef_to_ned, {target[0] - s.ecef_m[0], target[1] - s.ecef_m[1], target[2] - s.ecef_m[2]}));
}

// Radio line of sight over a 4/3 Earth: 4.12 km * (sqrt(h1) + sqrt(h2)), heights in metres above terrain.
inline double radio_horizon_m(double h1_m, double h2_m) {
    return 4120.0 * (std::sqrt(std::max(0.0, h1_m)) + std::sqrt(std::max(0.0, h2_m)));
}

}  // namespace hilgate::models::detail
