#pragma once
// The true state of the aircraft (and its surroundings) that every sensor model reads. SI units, angles in
// radians; the quantity table converts to the CSV/config names (angles in degrees).
#include <array>
#include <optional>
#include <span>
#include <string_view>

#include "models/truth/atmosphere.hpp"
#include "models/truth/memo.hpp"

namespace hilgate::models {

struct TruthState {
    double t_s = 0.0;    // time since the start of the truth source
    double utc_s = 0.0;  // UTC as Unix seconds (sidereal time, satellite positions)

    double lat_rad = 0.0;
    double lon_rad = 0.0;
    double height_m = 0.0;  // above the WGS-84 ellipsoid, taken as mean sea level (geoid neglected)

    double v_north_mps = 0.0;
    double v_east_mps = 0.0;
    double v_down_mps = 0.0;
    double a_north_mps2 = 0.0;  // kinematic acceleration (NED)
    double a_east_mps2 = 0.0;
    double a_down_mps2 = 0.0;

    double heading_rad = 0.0;         // true heading psi
    double pitch_rad = 0.0;           // theta
    double roll_rad = 0.0;            // gamma, right wing down positive
    double heading_rate_radps = 0.0;  // Euler angle rates (set by the source) ...
    double pitch_angle_rate_radps = 0.0;
    double roll_angle_rate_radps = 0.0;
    double roll_rate_radps = 0.0;        // ... and the body rates derived from them: body p
    double pitch_rate_radps = 0.0;       // body q
    double yaw_rate_radps = 0.0;         // body r
    double specific_force_x_mps2 = 0.0;  // body axes: x forward, y right, z down
    double specific_force_y_mps2 = 0.0;
    double specific_force_z_mps2 = 0.0;

    double static_pressure_pa = 0.0;
    double static_temperature_k = 0.0;
    double pressure_altitude_m = 0.0;  // H_a
    double terrain_height_m = 0.0;
    double height_above_terrain_m = 0.0;  // H_i

    double tas_mps = 0.0;
    double cas_mps = 0.0;
    double mach = 0.0;
    double ground_speed_mps = 0.0;
    double vertical_speed_mps = 0.0;  // up positive
    double track_rad = 0.0;
    double drift_angle_rad = 0.0;  // track - heading
    double wind_north_mps = 0.0;   // velocity of the air mass (towards)
    double wind_east_mps = 0.0;
    double magnetic_variation_rad = 0.0;  // east positive: magnetic heading = true - variation
    double magnetic_heading_rad = 0.0;

    // Derived once per state for the line-of-sight models: ECEF position and the ECEF -> NED rotation (row
    // major).
    std::array<double, 3> ecef_m{};
    std::array<double, 9> ecef_to_ned{};
    std::array<double, 9> ned_to_body{};  // attitude rotation (body x forward, y right, z down), row major
    double sin_heading = 0.0, cos_heading = 1.0;  // of heading_rad, pitch_rad, roll_rad (cardan error, axes)
    double sin_pitch = 0.0, cos_pitch = 1.0;
    double sin_roll = 0.0, cos_roll = 1.0;

    // The second aircraft (inter-aircraft navigation).
    double other_lat_rad = 0.0;
    double other_lon_rad = 0.0;
    double other_height_m = 0.0;
    double other_v_north_mps = 0.0;
    double other_v_east_mps = 0.0;
    double other_v_down_mps = 0.0;
};

// Conditions that turn geometric height into pressure quantities.
struct AtmosphereConditions {
    double qnh_pa = 101325.0;      // sea-level pressure
    double isa_deviation_k = 0.0;  // temperature offset from ISA
};

// Fills the derived quantities (pressure altitude, airspeeds, ground speed, track, drift, magnetic heading,
// specific force, height above terrain, ECEF position, rotations and attitude sines) from position, velocity,
// attitude, accelerations, wind, terrain.
void complete_truth(TruthState& s, const AtmosphereConditions& atmosphere);
// The costly pure functions of complete_truth, remembered between the states of one truth source: the same
// results, without recomputing those that steady flight leaves unchanged.
struct TruthMemo {
    SinCosMemo heading, pitch, roll;
    Memo<isa::pressure_altitude_m> msl_pressure_altitude;
    Memo<isa::pressure_pa> static_pressure;
    Memo<isa::cas_from_impact_pressure_mps> cas;
    Memo2<atan2_rad> track;
};
void complete_truth(TruthState& s, const AtmosphereConditions& atmosphere, TruthMemo& memo);

// One named truth quantity as it appears in CSV files (`truth.<name>`) and fault conditions.
struct TruthQuantity {
    std::string_view name;
    std::string_view unit;
    double (*get)(const TruthState&);
};
std::span<const TruthQuantity> truth_quantities();
std::optional<double> truth_value(const TruthState& s, std::string_view name);

// A source of truth. `at(t_s)` returns the state at time t_s (seconds from the source's start); calls with
// non-decreasing t are the fast path, any t >= 0 is allowed. Past `duration_s()` a profile levels off and
// flies straight on at its last speed; a CSV source holds its last row.
class TruthSource {
  public:
    virtual ~TruthSource() = default;
    virtual TruthState at(double t_s) = 0;
    virtual double duration_s() const = 0;
};

}  // namespace hilgate::models
