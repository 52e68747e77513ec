#pragma once
// Seed 3.2 formulas shared by the heading system model and its tests.
#include <cmath>

#include "models/truth/wgs84.hpp"

namespace hilgate::models::heading {

// Cardan (gimbal) error at roll gamma, pitch neglected: arctan(tan psi * cos gamma) - psi, in (-pi, pi].
inline double cardan_error_rad(double heading_rad, double roll_rad) {
    const double measured = std::atan2(std::sin(heading_rad) * std::cos(roll_rad), std::cos(heading_rad));
    return wgs84::wrap_pi(measured - heading_rad);
}

// Rate of the gyro semi-compass's methodical error from the Earth's rotation and the meridian convergence:
// lambda_dot sin(phi) + Omega_E (sin(phi) - sin(phi_compensator)).
inline double methodical_rate_radps(double lat_rad, double lon_rate_radps, double compensator_lat_rad) {
    return lon_rate_radps * std::sin(lat_rad) +
           wgs84::kEarthRate_radps * (std::sin(lat_rad) - std::sin(compensator_lat_rad));
}

}  // namespace hilgate::models::heading
