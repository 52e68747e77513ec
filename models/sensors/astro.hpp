#pragma once
// Seed 3.8: spherical astronomy for the astrocompass and the astro-orientator. A small catalogue of bright
// stars (J2000, precession neglected), Greenwich mean sidereal time, horizontal coordinates, the azimuth
// error coefficients and the two-star position fix. Spherical Earth; refraction neglected.
#include <span>
#include <string_view>

namespace hilgate::models::astro {

struct Star {
    std::string_view name;
    double ra_deg;   // right ascension, J2000
    double dec_deg;  // declination, J2000
    double magnitude;
};
std::span<const Star> bright_stars();

// Greenwich mean sidereal time (IAU 1982) for UTC Unix seconds (UT1 - UTC neglected), radians [0, 2 pi).
double gmst_rad(double utc_s);

struct Horizontal {
    double azimuth_rad;   // from north, clockwise
    double altitude_rad;  // above the horizon
};
// sin h = sin phi sin d + cos phi cos d cos t, t = GMST + lambda - alpha (east longitude positive).
Horizontal horizontal(double lat_rad, double lon_rad, double gmst_rad, double ra_rad, double dec_rad);

// Partial derivatives of the computed star azimuth A with respect to longitude and latitude:
// dA/dlambda = sin phi - cos phi tan h cos A, dA/dphi = tan h sin A.
struct AzimuthSensitivity {
    double per_lon;
    double per_lat;
};
AzimuthSensitivity azimuth_sensitivity(double lat_rad, double azimuth_rad, double altitude_rad);
// Partial derivatives of the star altitude: dh/dphi = cos A, dh/dlambda = cos phi sin A.
struct AltitudeGradient {
    double per_lat;
    double per_lon;
};
AltitudeGradient altitude_gradient(double lat_rad, double azimuth_rad);

struct Fix {
    double lat_rad;
    double lon_rad;
    int iterations;
    bool converged;
};
// Solves the two altitude equations for (phi, lambda) by Newton's method from an initial guess.
Fix two_star_fix(double h1_rad, double ra1_rad, double dec1_rad, double h2_rad, double ra2_rad,
                 double dec2_rad, double gmst_rad, double guess_lat_rad, double guess_lon_rad);

}  // namespace hilgate::models::astro
