#pragma once
// WGS-84 geodesy: geodetic <-> ECEF <-> local NED, radii of curvature, normal gravity, great-circle course
// and distance. Angles in radians, lengths in metres.
#include <array>

namespace hilgate::models::wgs84 {

constexpr double kSemiMajorAxis_m = 6378137.0;
constexpr double kFlattening = 1.0 / 298.257223563;
constexpr double kEccentricity2 = kFlattening * (2.0 - kFlattening);
constexpr double kEarthRate_radps = 7.2921151467e-5;
constexpr double kGM_m3ps2 = 3.986004418e14;
constexpr double kMeanRadius_m = 6371008.8;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kSpeedOfLight_mps = 299792458.0;

using Vec3 = std::array<double, 3>;

struct Geodetic {
    double lat_rad = 0.0;
    double lon_rad = 0.0;
    double height_m = 0.0;
};

// Meridian radius of curvature M(phi).
double meridian_radius_m(double lat_rad);
// Prime-vertical radius of curvature N(phi).
double prime_vertical_radius_m(double lat_rad);
// Somigliana normal gravity at the ellipsoid with the free-air height correction.
double normal_gravity_mps2(double lat_rad, double height_m);
// The same from sin(latitude), for callers that have it (the truth state's rotation: -ecef_to_ned[8]).
double meridian_radius_from_sin_m(double sin_lat);
double prime_vertical_radius_from_sin_m(double sin_lat);
double normal_gravity_from_sin_mps2(double sin_lat, double height_m);

Vec3 ecef_from_geodetic(const Geodetic& g);
// Bowring's iteration; converges to sub-millimetre in three passes for aircraft heights.
Geodetic geodetic_from_ecef(const Vec3& r);

// Rotation from ECEF to NED at (lat, lon), row major: ned = R * ecef.
std::array<double, 9> ecef_to_ned_rotation(double lat_rad, double lon_rad);
Vec3 ned_from_ecef_delta(const Geodetic& origin, const Vec3& delta_ecef);
Vec3 ecef_delta_from_ned(const Geodetic& origin, const Vec3& ned);
// NED position of `point` relative to `origin` (exact, through ECEF).
Vec3 ned_between(const Geodetic& origin, const Geodetic& point);

// Great-circle (orthodromic) initial course from a to b, radians clockwise from north, on the mean sphere.
double great_circle_course_rad(double lat1, double lon1, double lat2, double lon2);
// Great-circle distance on the mean sphere.
double great_circle_distance_m(double lat1, double lon1, double lat2, double lon2);

namespace detail {
double wrap_pi_far(double a);
double wrap_two_pi_far(double a);
double wrap_360_far(double deg);
double wrap_180_far(double deg);
}  // namespace detail

// Wrapping is on every model's step: the common cases (within one turn) are inline, the rest out of line.
// Wraps an angle to (-pi, pi].
inline double wrap_pi(double a) {
    if (a > -kPi && a <= kPi) return a;
    if (a > kPi && a <= 3.0 * kPi) return a - 2.0 * kPi;
    if (a <= -kPi && a > -3.0 * kPi) return a + 2.0 * kPi;
    return detail::wrap_pi_far(a);
}
// Wraps an angle to [0, 2 pi). Within one turn either side, the far path's fmod returns a itself or
// a - 2 pi (exact: Sterbenz), so these add or subtract directly, with its rounding-up guard.
inline double wrap_two_pi(double a) {
    if (a >= 0.0 && a < 2.0 * kPi) return a;
    if (a < 0.0 && a > -2.0 * kPi) {
        const double r = a + 2.0 * kPi;
        return r >= 2.0 * kPi ? 0.0 : r;
    }
    if (a >= 2.0 * kPi && a < 4.0 * kPi) return a - 2.0 * kPi;
    return detail::wrap_two_pi_far(a);
}
// Wraps degrees to [0, 360), the same way.
inline double wrap_360(double deg) {
    if (deg >= 0.0 && deg < 360.0) return deg;
    if (deg < 0.0 && deg > -360.0) {
        const double r = deg + 360.0;
        return r >= 360.0 ? 0.0 : r;
    }
    if (deg >= 360.0 && deg < 720.0) return deg - 360.0;
    return detail::wrap_360_far(deg);
}
// Wraps degrees to (-180, 180].
inline double wrap_180(double deg) {
    if (deg > -180.0 && deg <= 180.0) return deg;
    if (deg > 180.0 && deg <= 540.0) return deg - 360.0;
    if (deg <= -180.0 && deg > -540.0) return deg + 360.0;
    return detail::wrap_180_far(deg);
}

}  // namespace hilgate::models::wgs84
