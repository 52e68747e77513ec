#pragma once
// Internal: the part of the truth state a navigation sensor keeps between steps to form its outputs on demand
// (position, velocity, attitude, the sines it needs): a quarter of the full state, copied on every step.
#include "models/truth/truth_state.hpp"
#include "models/truth/wgs84.hpp"

namespace hilgate::models::detail {

struct NavTruth {
    double lat_rad = 0.0, lon_rad = 0.0, height_m = 0.0;
    double sin_lat = 0.0, cos_lat = 1.0;
    double v_north_mps = 0.0, v_east_mps = 0.0, v_down_mps = 0.0, ground_speed_mps = 0.0, track_rad = 0.0;
    double heading_rad = 0.0, pitch_rad = 0.0, roll_rad = 0.0, sin_heading = 0.0, cos_heading = 1.0;

    NavTruth() = default;
    explicit NavTruth(const TruthState& s)
        : lat_rad(s.lat_rad),
          lon_rad(s.lon_rad),
          height_m(s.height_m),
          sin_lat(-s.ecef_to_ned[8]),
          cos_lat(s.ecef_to_ned[2]),
          v_north_mps(s.v_north_mps),
          v_east_mps(s.v_east_mps),
          v_down_mps(s.v_down_mps),
          ground_speed_mps(s.ground_speed_mps),
          track_rad(s.track_rad),
          heading_rad(s.heading_rad),
          pitch_rad(s.pitch_rad),
          roll_rad(s.roll_rad),
          sin_heading(s.sin_heading),
          cos_heading(s.cos_heading) {}
    // Metres per radian of latitude and of longitude at this point.
    double north_radius_m() const { return wgs84::meridian_radius_from_sin_m(sin_lat) + height_m; }
    double east_radius_m() const {
        return (wgs84::prime_vertical_radius_from_sin_m(sin_lat) + height_m) * cos_lat;
    }
};

}  // namespace hilgate::models::detail
