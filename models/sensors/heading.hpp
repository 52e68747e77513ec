#pragma once
// Seed 3.2 formulas shared by the heading system model and its tests.
#include <cmath>

#include "models/truth/wgs84.hpp"

namespace hilgate::models::heading {

// Cardan (gimbal) error at roll gamma, pitch neglected: arctan(tan psi * cos gamma) - psi, in (-pi, pi].
// The same from the sines and cosines the truth state carries.
inline double cardan_error_rad(double heading_rad, double sin_heading, double cos_heading, double cos_roll) {
    return wgs84::wrap_pi(std::atan2(sin_heading * cos_roll, cos_heading) - heading_rad);
}
inline double cardan_error_rad(double heading_rad, double roll_rad) {
    return cardan_error_rad(heading_rad, std::sin(heading_rad), std::cos(heading_rad), std::cos(roll_rad));
}

// Rate of the gyro semi-compass's methodical error from the Earth's rotation and the meridian convergence:
// lambda_dot sin(phi) + Omega_E (sin(phi) - sin(phi_compensator)).
inline double methodical_rate_from_sin_radps(double sin_lat, double lon_rate_radps,
                                             double sin_compensator_lat) {
    return lon_rate_radps * sin_lat + wgs84::kEarthRate_radps * (sin_lat - sin_compensator_lat);
}
inline double methodical_rate_radps(double lat_rad, double lon_rate_radps, double compensator_lat_rad) {
    return methodical_rate_from_sin_radps(std::sin(lat_rad), lon_rate_radps, std::sin(compensator_lat_rad));
}

}  // namespace hilgate::models::heading
