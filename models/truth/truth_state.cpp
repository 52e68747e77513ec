#include "models/truth/truth_state.hpp"

#include <array>
#include <cmath>

#include "models/truth/atmosphere.hpp"
#include "models/truth/wgs84.hpp"

namespace hilgate::models {

void complete_truth(TruthState& s, const AtmosphereConditions& atm) {
    using namespace wgs84;
    const double msl_pressure_altitude = isa::pressure_altitude_m(atm.qnh_pa);
    const double geopotential = isa::geopotential_m(s.height_m);
    s.pressure_altitude_m = msl_pressure_altitude + geopotential * isa::kT0_k / (isa::kT0_k + atm.isa_deviation_k);
    s.static_pressure_pa = isa::pressure_pa(s.pressure_altitude_m);
    s.static_temperature_k = isa::temperature_k(s.pressure_altitude_m) + atm.isa_deviation_k;
    s.height_above_terrain_m = s.height_m - s.terrain_height_m;

    const double air_n = s.v_north_mps - s.wind_north_mps;
    const double air_e = s.v_east_mps - s.wind_east_mps;
    s.tas_mps = std::sqrt(air_n * air_n + air_e * air_e + s.v_down_mps * s.v_down_mps);
    const double a = isa::speed_of_sound_mps(s.static_temperature_k);
    s.mach = s.tas_mps / a;
    s.cas_mps = isa::cas_from_impact_pressure_mps(isa::impact_pressure_from_mach_pa(s.mach, s.static_pressure_pa));
    s.ground_speed_mps = std::hypot(s.v_north_mps, s.v_east_mps);
    s.vertical_speed_mps = -s.v_down_mps;
    s.track_rad = s.ground_speed_mps > 1e-6 ? wrap_two_pi(std::atan2(s.v_east_mps, s.v_north_mps)) : s.heading_rad;
    s.drift_angle_rad = wrap_pi(s.track_rad - s.heading_rad);
    s.magnetic_heading_rad = wrap_two_pi(s.heading_rad - s.magnetic_variation_rad);

    // Specific force f = a - g in NED, rotated into body axes (x forward, y right, z down).
    const double g = normal_gravity_mps2(s.lat_rad, s.height_m);
    const std::array<double, 3> f{s.a_north_mps2, s.a_east_mps2, s.a_down_mps2 - g};
    const double cp = std::cos(s.heading_rad), sp = std::sin(s.heading_rad);
    const double ct = std::cos(s.pitch_rad), st = std::sin(s.pitch_rad);
    const double cr = std::cos(s.roll_rad), sr = std::sin(s.roll_rad);
    s.specific_force_x_mps2 = ct * cp * f[0] + ct * sp * f[1] - st * f[2];
    s.specific_force_y_mps2 = (sr * st * cp - cr * sp) * f[0] + (sr * st * sp + cr * cp) * f[1] + sr * ct * f[2];
    s.specific_force_z_mps2 = (cr * st * cp + sr * sp) * f[0] + (cr * st * sp - sr * cp) * f[1] + cr * ct * f[2];
}

namespace {
constexpr double kRad2Deg = 180.0 / wgs84::kPi;
// clang-format off
const std::array kQuantities{
    TruthQuantity{"latitude_deg", "deg", [](const TruthState& s) { return s.lat_rad * kRad2Deg; }},
    TruthQuantity{"longitude_deg", "deg", [](const TruthState& s) { return s.lon_rad * kRad2Deg; }},
    TruthQuantity{"height_m", "m", [](const TruthState& s) { return s.height_m; }},
    TruthQuantity{"velocity_north_mps", "m/s", [](const TruthState& s) { return s.v_north_mps; }},
    TruthQuantity{"velocity_east_mps", "m/s", [](const TruthState& s) { return s.v_east_mps; }},
    TruthQuantity{"velocity_down_mps", "m/s", [](const TruthState& s) { return s.v_down_mps; }},
    TruthQuantity{"accel_north_mps2", "m/s^2", [](const TruthState& s) { return s.a_north_mps2; }},
    TruthQuantity{"accel_east_mps2", "m/s^2", [](const TruthState& s) { return s.a_east_mps2; }},
    TruthQuantity{"accel_down_mps2", "m/s^2", [](const TruthState& s) { return s.a_down_mps2; }},
    TruthQuantity{"heading_deg", "deg", [](const TruthState& s) { return s.heading_rad * kRad2Deg; }},
    TruthQuantity{"pitch_deg", "deg", [](const TruthState& s) { return s.pitch_rad * kRad2Deg; }},
    TruthQuantity{"roll_deg", "deg", [](const TruthState& s) { return s.roll_rad * kRad2Deg; }},
    TruthQuantity{"roll_rate_degps", "deg/s", [](const TruthState& s) { return s.roll_rate_radps * kRad2Deg; }},
    TruthQuantity{"pitch_rate_degps", "deg/s", [](const TruthState& s) { return s.pitch_rate_radps * kRad2Deg; }},
    TruthQuantity{"yaw_rate_degps", "deg/s", [](const TruthState& s) { return s.yaw_rate_radps * kRad2Deg; }},
    TruthQuantity{"pressure_altitude_m", "m", [](const TruthState& s) { return s.pressure_altitude_m; }},
    TruthQuantity{"static_pressure_pa", "Pa", [](const TruthState& s) { return s.static_pressure_pa; }},
    TruthQuantity{"static_temperature_k", "K", [](const TruthState& s) { return s.static_temperature_k; }},
    TruthQuantity{"terrain_height_m", "m", [](const TruthState& s) { return s.terrain_height_m; }},
    TruthQuantity{"height_above_terrain_m", "m", [](const TruthState& s) { return s.height_above_terrain_m; }},
    TruthQuantity{"cas_mps", "m/s", [](const TruthState& s) { return s.cas_mps; }},
    TruthQuantity{"tas_mps", "m/s", [](const TruthState& s) { return s.tas_mps; }},
    TruthQuantity{"mach", "1", [](const TruthState& s) { return s.mach; }},
    TruthQuantity{"ground_speed_mps", "m/s", [](const TruthState& s) { return s.ground_speed_mps; }},
    TruthQuantity{"vertical_speed_mps", "m/s", [](const TruthState& s) { return s.vertical_speed_mps; }},
    TruthQuantity{"track_deg", "deg", [](const TruthState& s) { return s.track_rad * kRad2Deg; }},
    TruthQuantity{"drift_angle_deg", "deg", [](const TruthState& s) { return s.drift_angle_rad * kRad2Deg; }},
    TruthQuantity{"wind_north_mps", "m/s", [](const TruthState& s) { return s.wind_north_mps; }},
    TruthQuantity{"wind_east_mps", "m/s", [](const TruthState& s) { return s.wind_east_mps; }},
    TruthQuantity{"magnetic_variation_deg", "deg", [](const TruthState& s) { return s.magnetic_variation_rad * kRad2Deg; }},
    TruthQuantity{"magnetic_heading_deg", "deg", [](const TruthState& s) { return s.magnetic_heading_rad * kRad2Deg; }},
    TruthQuantity{"other_latitude_deg", "deg", [](const TruthState& s) { return s.other_lat_rad * kRad2Deg; }},
    TruthQuantity{"other_longitude_deg", "deg", [](const TruthState& s) { return s.other_lon_rad * kRad2Deg; }},
    TruthQuantity{"other_height_m", "m", [](const TruthState& s) { return s.other_height_m; }},
};
// clang-format on
}  // namespace

std::span<const TruthQuantity> truth_quantities() { return kQuantities; }

std::optional<double> truth_value(const TruthState& s, std::string_view name) {
    for (const auto& q : kQuantities)
        if (q.name == name) return q.get(s);
    return std::nullopt;
}

}  // namespace hilgate::models
