#include "models/truth/wgs84.hpp"

#include <algorithm>
#include <cmath>

namespace hilgate::models::wgs84 {

double meridian_radius_m(double lat_rad) {
    return meridian_radius_from_sin_m(std::sin(lat_rad));
}
double prime_vertical_radius_m(double lat_rad) {
    return prime_vertical_radius_from_sin_m(std::sin(lat_rad));
}
double normal_gravity_mps2(double lat_rad, double height_m) {
    return normal_gravity_from_sin_mps2(std::sin(lat_rad), height_m);
}

double meridian_radius_from_sin_m(double s) {
    const double w2 = 1.0 - kEccentricity2 * s * s;
    return kSemiMajorAxis_m * (1.0 - kEccentricity2) / (w2 * std::sqrt(w2));
}

double prime_vertical_radius_from_sin_m(double s) {
    return kSemiMajorAxis_m / std::sqrt(1.0 - kEccentricity2 * s * s);
}

double normal_gravity_from_sin_mps2(double sin_lat, double height_m) {
    constexpr double g_e = 9.7803253359;
    constexpr double k = 0.00193185265241;
    const double s2 = sin_lat * sin_lat;
    const double g0 = g_e * (1.0 + k * s2) / std::sqrt(1.0 - kEccentricity2 * s2);
    return g0 * (1.0 - 2.0 * height_m / kSemiMajorAxis_m);
}

Vec3 ecef_from_geodetic(const Geodetic& g) {
    const double n = prime_vertical_radius_m(g.lat_rad);
    const double cl = std::cos(g.lat_rad);
    return {(n + g.height_m) * cl * std::cos(g.lon_rad), (n + g.height_m) * cl * std::sin(g.lon_rad),
            (n * (1.0 - kEccentricity2) + g.height_m) * std::sin(g.lat_rad)};
}

Geodetic geodetic_from_ecef(const Vec3& r) {
    const double p = std::hypot(r[0], r[1]);
    const double lon = std::atan2(r[1], r[0]);
    if (p < 1e-9) {
        const double b = kSemiMajorAxis_m * (1.0 - kFlattening);
        return {r[2] >= 0 ? kPi / 2 : -kPi / 2, 0.0, std::abs(r[2]) - b};
    }
    double lat = std::atan2(r[2], p * (1.0 - kEccentricity2));
    double h = 0.0;
    for (int i = 0; i < 5; ++i) {
        const double n = prime_vertical_radius_m(lat);
        h = p / std::cos(lat) - n;
        lat = std::atan2(r[2], p * (1.0 - kEccentricity2 * n / (n + h)));
    }
    const double n = prime_vertical_radius_m(lat);
    if (std::abs(lat) < 1.0)
        h = p / std::cos(lat) - n;
    else
        h = r[2] / std::sin(lat) - n * (1.0 - kEccentricity2);
    return {lat, lon, h};
}

std::array<double, 9> ecef_to_ned_rotation(double lat_rad, double lon_rad) {
    const double sl = std::sin(lat_rad), cl = std::cos(lat_rad);
    const double so = std::sin(lon_rad), co = std::cos(lon_rad);
    return {-sl * co, -sl * so, cl, -so, co, 0.0, -cl * co, -cl * so, -sl};
}

Vec3 ned_from_ecef_delta(const Geodetic& origin, const Vec3& d) {
    const auto m = ecef_to_ned_rotation(origin.lat_rad, origin.lon_rad);
    return {m[0] * d[0] + m[1] * d[1] + m[2] * d[2], m[3] * d[0] + m[4] * d[1] + m[5] * d[2],
            m[6] * d[0] + m[7] * d[1] + m[8] * d[2]};
}

Vec3 ecef_delta_from_ned(const Geodetic& origin, const Vec3& v) {
    const auto m = ecef_to_ned_rotation(origin.lat_rad, origin.lon_rad);
    return {m[0] * v[0] + m[3] * v[1] + m[6] * v[2], m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
            m[2] * v[0] + m[5] * v[1] + m[8] * v[2]};
}

Vec3 ned_between(const Geodetic& origin, const Geodetic& point) {
    const Vec3 a = ecef_from_geodetic(origin);
    const Vec3 b = ecef_from_geodetic(point);
    return ned_from_ecef_delta(origin, {b[0] - a[0], b[1] - a[1], b[2] - a[2]});
}

double great_circle_course_rad(double lat1, double lon1, double lat2, double lon2) {
    const double dl = lon2 - lon1;
    const double y = std::sin(dl) * std::cos(lat2);
    const double x = std::cos(lat1) * std::sin(lat2) - std::sin(lat1) * std::cos(lat2) * std::cos(dl);
    return wrap_two_pi(std::atan2(y, x));
}

double great_circle_distance_m(double lat1, double lon1, double lat2, double lon2) {
    const double sdlat = std::sin(0.5 * (lat2 - lat1));
    const double sdlon = std::sin(0.5 * (lon2 - lon1));
    const double a = sdlat * sdlat + std::cos(lat1) * std::cos(lat2) * sdlon * sdlon;
    return 2.0 * kMeanRadius_m * std::asin(std::min(1.0, std::sqrt(a)));
}

namespace detail {
double wrap_pi_far(double a) {
    a = std::remainder(a, 2.0 * kPi);
    if (a <= -kPi) a += 2.0 * kPi;
    return a;
}

double wrap_two_pi_far(double a) {
    a = std::fmod(a, 2.0 * kPi);
    if (a < 0.0) a += 2.0 * kPi;
    return a >= 2.0 * kPi ? 0.0 : a;
}

double wrap_360_far(double deg) {
    deg = std::fmod(deg, 360.0);
    if (deg < 0.0) deg += 360.0;
    return deg >= 360.0 ? 0.0 : deg;
}

double wrap_180_far(double deg) {
    deg = std::remainder(deg, 360.0);
    if (deg <= -180.0) deg += 360.0;
    return deg;
}
}  // namespace detail

}  // namespace hilgate::models::wgs84
