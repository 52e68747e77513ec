#pragma once
// Seed 3.9: GNSS. A Walker constellation (GPS-like 24/6/1 by default), the pseudorange equations as the seed
// states them (D_i = |r_i - r| + c*dt, and the rate D_i' = (r_i - r).(v_i - v)/R_i + dD'), and their
// iterative least-squares solution with DOPs and residuals. No Earth-rotation, ionosphere or troposphere
// terms.
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>

#include "models/truth/wgs84.hpp"

namespace hilgate::models::gnss {

using wgs84::Vec3;
constexpr std::size_t kMaxSatellites = 64;

struct SatelliteState {
    int id = 0;  // 1-based PRN-like number
    Vec3 position_m{};
    Vec3 velocity_mps{};
};

struct WalkerConstellation {
    int satellites = 24;
    int planes = 6;
    int phasing = 1;
    double inclination_deg = 55.0;
    double orbit_radius_m = 26559700.0;
    // ECEF positions and velocities (circular Kepler orbits, Earth rotation) at t_s seconds of constellation
    // time. Writes min(out.size(), satellites) entries and returns the count.
    std::size_t at(double t_s, std::span<SatelliteState> out) const;
};

// Elevation of a satellite seen from an ECEF position, radians.
double elevation_rad(const Vec3& receiver_ecef, const Vec3& satellite_ecef);

struct Observation {
    Vec3 position_m{};
    Vec3 velocity_mps{};
    double pseudorange_m = 0.0;
    double pseudorange_rate_mps = 0.0;
    bool has_rate = false;
};

struct Solution {
    Vec3 position_m{};
    double clock_bias_m = 0.0;
    bool has_velocity = false;
    Vec3 velocity_mps{};
    double clock_drift_mps = 0.0;
    double gdop = 0.0, pdop = 0.0, hdop = 0.0, vdop = 0.0, tdop = 0.0;
    // (H^T H)^-1 in ECEF + clock, row major 4x4: the covariance per unit pseudorange variance.
    std::array<double, 16> cofactor{};
    // The position block of the cofactor in local NED at the solution, row major 3x3.
    std::array<double, 9> cofactor_ned{};
    std::array<double, kMaxSatellites> residuals_m{};  // post-fit pseudorange residuals, first `count`
    std::size_t count = 0;
    int iterations = 0;
};

enum class SolveError { too_few_satellites, too_many_satellites, singular_geometry, no_convergence };
std::string_view to_string(SolveError e);

struct SolveOptions {
    // Sagnac term: each satellite position is rotated by Omega_E * (range / c) about the Earth's axis (its
    // ECEF coordinates at transmission time expressed in the frame at reception). Off by default.
    bool earth_rotation = false;
};

// Gauss-Newton for position and clock bias from `initial` (default: the Earth's centre), then the linear
// solution for velocity and clock drift when every observation has a rate. No heap allocation.
std::optional<Solution> solve(std::span<const Observation> observations, SolveError* error = nullptr,
                              const Vec3& initial = {0.0, 0.0, 0.0}, SolveOptions options = {});

}  // namespace hilgate::models::gnss
