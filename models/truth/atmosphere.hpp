#pragma once
// ISA standard atmosphere (ICAO Doc 7488) up to 32 km geopotential altitude, and the subsonic airspeed
// relations (CAS <-> impact pressure <-> Mach <-> TAS). SI units.

namespace hilgate::models::isa {

constexpr double kP0_pa = 101325.0;
constexpr double kT0_k = 288.15;
constexpr double kRho0_kgpm3 = 1.225;
constexpr double kG0_mps2 = 9.80665;
constexpr double kR_jpkgk = 287.05287;
constexpr double kGamma = 1.4;
constexpr double kA0_mps = 340.293988026089;  // sqrt(gamma R T0)

// Static pressure at a pressure (geopotential ISA) altitude.
double pressure_pa(double pressure_altitude_m);
// Pressure altitude of a static pressure (inverse of pressure_pa).
double pressure_altitude_m(double pressure_pa);
// ISA temperature at a pressure altitude.
double temperature_k(double pressure_altitude_m);
double speed_of_sound_mps(double temperature_k);
double density_kgpm3(double pressure_pa, double temperature_k);
// Geopotential altitude of a geometric height above mean sea level.
double geopotential_m(double geometric_m);

// Impact pressure qc for a calibrated airspeed (subsonic St Venant).
double impact_pressure_from_cas_pa(double cas_mps);
double cas_from_impact_pressure_mps(double qc_pa);
double mach_from_impact_pressure(double qc_pa, double static_pa);
double impact_pressure_from_mach_pa(double mach, double static_pa);
// TAS -> Mach -> impact pressure -> CAS at a static pressure and temperature, and back.
double cas_from_tas_mps(double tas_mps, double static_pa, double temperature_k);
double tas_from_cas_mps(double cas_mps, double static_pa, double temperature_k);

}  // namespace hilgate::models::isa
