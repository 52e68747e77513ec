#include "models/sensors/astro.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "models/truth/wgs84.hpp"

namespace hilgate::models::astro {
namespace {
// clang-format off
constexpr std::array kStars{
    Star{"Sirius", 101.2872, -16.7161, -1.46},   Star{"Canopus", 95.9880, -52.6957, -0.74},
    Star{"Arcturus", 213.9153, 19.1824, -0.05},  Star{"Vega", 279.2347, 38.7837, 0.03},
    Star{"Capella", 79.1723, 45.9980, 0.08},     Star{"Rigel", 78.6345, -8.2016, 0.13},
    Star{"Procyon", 114.8255, 5.2250, 0.34},     Star{"Betelgeuse", 88.7929, 7.4071, 0.50},
    Star{"Altair", 297.6958, 8.8683, 0.77},      Star{"Aldebaran", 68.9802, 16.5093, 0.85},
    Star{"Antares", 247.3519, -26.4320, 0.96},   Star{"Spica", 201.2983, -11.1614, 0.97},
    Star{"Pollux", 116.3290, 28.0262, 1.14},     Star{"Fomalhaut", 344.4128, -29.6222, 1.16},
    Star{"Deneb", 310.3580, 45.2803, 1.25},      Star{"Regulus", 152.0930, 11.9672, 1.35},
    Star{"Dubhe", 165.9320, 61.7511, 1.79},      Star{"Polaris", 37.9546, 89.2641, 1.98},
};
// clang-format on
}  // namespace

std::span<const Star> bright_stars() {
    return kStars;
}

double gmst_rad(double utc_s) {
    const double d = (utc_s - 946728000.0) / 86400.0;  // days from J2000.0 (2000-01-01 12:00)
    const double t = d / 36525.0;
    const double deg = 280.46061837 + 360.98564736629 * d + 0.000387933 * t * t - t * t * t / 38710000.0;
    return wgs84::wrap_two_pi(deg * wgs84::kDeg);
}

Horizontal horizontal(double lat, double lon, double gmst, double ra, double dec) {
    const double t = gmst + lon - ra;
    const double sd = std::sin(dec), cd = std::cos(dec), sp = std::sin(lat), cp = std::cos(lat);
    const double st = std::sin(t), ct = std::cos(t);
    const double sin_h = sp * sd + cp * cd * ct;
    const double az = std::atan2(-cd * st, sd * cp - cd * ct * sp);
    return {wgs84::wrap_two_pi(az), std::asin(std::clamp(sin_h, -1.0, 1.0))};
}

AzimuthSensitivity azimuth_sensitivity(double lat, double az, double alt) {
    const double th = std::tan(alt);
    return {std::sin(lat) - std::cos(lat) * th * std::cos(az), th * std::sin(az)};
}

AltitudeGradient altitude_gradient(double lat, double az) {
    return {std::cos(az), std::cos(lat) * std::sin(az)};
}

Fix two_star_fix(double h1, double ra1, double dec1, double h2, double ra2, double dec2, double gmst,
                 double lat, double lon) {
    for (int i = 1; i <= 20; ++i) {
        const Horizontal s1 = horizontal(lat, lon, gmst, ra1, dec1);
        const Horizontal s2 = horizontal(lat, lon, gmst, ra2, dec2);
        const AltitudeGradient g1 = altitude_gradient(lat, s1.azimuth_rad);
        const AltitudeGradient g2 = altitude_gradient(lat, s2.azimuth_rad);
        const double f1 = s1.altitude_rad - h1, f2 = s2.altitude_rad - h2;
        const double det = g1.per_lat * g2.per_lon - g1.per_lon * g2.per_lat;
        if (std::abs(det) < 1e-12) return {lat, lon, i, false};
        const double dlat = (f1 * g2.per_lon - f2 * g1.per_lon) / det;
        const double dlon = (g1.per_lat * f2 - g2.per_lat * f1) / det;
        lat -= dlat;
        lon -= dlon;
        if (std::abs(dlat) < 1e-13 && std::abs(dlon) < 1e-13) return {lat, lon, i, true};
    }
    return {lat, lon, 20, false};
}

}  // namespace hilgate::models::astro
