#include "models/truth/atmosphere.hpp"

#include <algorithm>
#include <cmath>

namespace hilgate::models::isa {
namespace {
constexpr double kLapse0 = -0.0065;  // K/m, 0..11 km
constexpr double kH11 = 11000.0;
constexpr double kT11 = 216.65;
constexpr double kH20 = 20000.0;
constexpr double kLapse20 = 0.001;                            // K/m, 20..32 km
constexpr double kExp0 = -kG0_mps2 / (kLapse0 * kR_jpkgk);    // 5.25588
constexpr double kExp20 = -kG0_mps2 / (kLapse20 * kR_jpkgk);  // -34.1632
const double kP11 = kP0_pa * std::pow(kT11 / kT0_k, kExp0);
const double kP20 = kP11 * std::exp(-kG0_mps2 * (kH20 - kH11) / (kR_jpkgk * kT11));
}  // namespace

double temperature_k(double h) {
    if (h <= kH11) return kT0_k + kLapse0 * h;
    if (h <= kH20) return kT11;
    return kT11 + kLapse20 * (h - kH20);
}

double pressure_pa(double h) {
    if (h <= kH11) return kP0_pa * std::pow(1.0 + kLapse0 * h / kT0_k, kExp0);
    if (h <= kH20) return kP11 * std::exp(-kG0_mps2 * (h - kH11) / (kR_jpkgk * kT11));
    return kP20 * std::pow(1.0 + kLapse20 * (h - kH20) / kT11, kExp20);
}

double pressure_altitude_m(double p) {
    if (p >= kP11) return kT0_k / kLapse0 * (std::pow(p / kP0_pa, 1.0 / kExp0) - 1.0);
    if (p >= kP20) return kH11 - kR_jpkgk * kT11 / kG0_mps2 * std::log(p / kP11);
    return kH20 + kT11 / kLapse20 * (std::pow(p / kP20, 1.0 / kExp20) - 1.0);
}

double speed_of_sound_mps(double t) {
    return std::sqrt(kGamma * kR_jpkgk * t);
}
double density_kgpm3(double p, double t) {
    return p / (kR_jpkgk * t);
}
double geopotential_m(double z) {
    return 6356766.0 * z / (6356766.0 + z);
}

double impact_pressure_from_cas_pa(double cas) {
    const double r = cas / kA0_mps;
    const double x = 1.0 + 0.2 * r * r;
    return kP0_pa * (x * x * x * std::sqrt(x) - 1.0);
}

double cas_from_impact_pressure_mps(double qc) {
    return kA0_mps * std::sqrt(std::max(0.0, 5.0 * (std::pow(qc / kP0_pa + 1.0, 2.0 / 7.0) - 1.0)));
}

double mach_from_impact_pressure(double qc, double p) {
    return std::sqrt(std::max(0.0, 5.0 * (std::pow(qc / p + 1.0, 2.0 / 7.0) - 1.0)));
}

double impact_pressure_from_mach_pa(double m, double p) {
    const double x = 1.0 + 0.2 * m * m;
    return p * (x * x * x * std::sqrt(x) - 1.0);  // x^3.5
}

double cas_from_tas_mps(double tas, double p, double t) {
    const double mach = tas / speed_of_sound_mps(t);
    return cas_from_impact_pressure_mps(impact_pressure_from_mach_pa(mach, p));
}

double tas_from_cas_mps(double cas, double p, double t) {
    return mach_from_impact_pressure(impact_pressure_from_cas_pa(cas), p) * speed_of_sound_mps(t);
}

}  // namespace hilgate::models::isa
