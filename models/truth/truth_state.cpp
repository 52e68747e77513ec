#include "models/truth/truth_state.hpp"

#include <array>
#include <cmath>

#include "models/truth/atmosphere.hpp"
#include "models/truth/bench_truth.hpp"
#include "models/truth/wgs84.hpp"

namespace hilgate::models {

void complete_truth(TruthState& s, const AtmosphereConditions& atm) {
    TruthMemo memo;
    complete_truth(s, atm, memo);
}

void complete_truth(TruthState& s, const AtmosphereConditions& atm, TruthMemo& memo) {
    using namespace wgs84;
    const double msl_pressure_altitude =
        atm.qnh_pa == isa::kP0_pa ? 0.0 : memo.msl_pressure_altitude(atm.qnh_pa);
    const double sl = std::sin(s.lat_rad), cl = std::cos(s.lat_rad), so = std::sin(s.lon_rad),
                 co = std::cos(s.lon_rad);
    const double n = prime_vertical_radius_from_sin_m(sl);
    s.ecef_m = {(n + s.height_m) * cl * co, (n + s.height_m) * cl * so,
                (n * (1.0 - kEccentricity2) + s.height_m) * sl};
    s.ecef_to_ned = {-sl * co, -sl * so, cl, -so, co, 0.0, -cl * co, -cl * so, -sl};
    const double geopotential = isa::geopotential_m(s.height_m);
    s.pressure_altitude_m =
        msl_pressure_altitude + geopotential * isa::kT0_k / (isa::kT0_k + atm.isa_deviation_k);
    s.static_pressure_pa = memo.static_pressure(s.pressure_altitude_m);
    s.static_temperature_k = isa::temperature_k(s.pressure_altitude_m) + atm.isa_deviation_k;
    s.height_above_terrain_m = s.height_m - s.terrain_height_m;

    const double air_n = s.v_north_mps - s.wind_north_mps;
    const double air_e = s.v_east_mps - s.wind_east_mps;
    s.tas_mps = std::sqrt(air_n * air_n + air_e * air_e + s.v_down_mps * s.v_down_mps);
    const double a = isa::speed_of_sound_mps(s.static_temperature_k);
    s.mach = s.tas_mps / a;
    s.cas_mps = memo.cas(isa::impact_pressure_from_mach_pa(s.mach, s.static_pressure_pa));
    s.ground_speed_mps = std::sqrt(s.v_north_mps * s.v_north_mps + s.v_east_mps * s.v_east_mps);
    s.vertical_speed_mps = -s.v_down_mps;
    s.track_rad =
        s.ground_speed_mps > 1e-6 ? wrap_two_pi(memo.track(s.v_east_mps, s.v_north_mps)) : s.heading_rad;
    s.drift_angle_rad = wrap_pi(s.track_rad - s.heading_rad);
    s.magnetic_heading_rad = wrap_two_pi(s.heading_rad - s.magnetic_variation_rad);

    // Specific force f = a - g in NED, rotated into body axes (x forward, y right, z down); body rates.
    const double g = normal_gravity_from_sin_mps2(sl, s.height_m);
    const std::array<double, 3> f{s.a_north_mps2, s.a_east_mps2, s.a_down_mps2 - g};
    memo.heading.update(s.heading_rad);
    memo.pitch.update(s.pitch_rad);
    memo.roll.update(s.roll_rad);
    const double cp = memo.heading.cos(), sp = memo.heading.sin();
    const double ct = memo.pitch.cos(), st = memo.pitch.sin();
    const double cr = memo.roll.cos(), sr = memo.roll.sin();
    fill_attitude(s, sp, cp, st, ct, sr, cr);
    const auto& b = s.ned_to_body;
    s.specific_force_x_mps2 = b[0] * f[0] + b[1] * f[1] + b[2] * f[2];
    s.specific_force_y_mps2 = b[3] * f[0] + b[4] * f[1] + b[5] * f[2];
    s.specific_force_z_mps2 = b[6] * f[0] + b[7] * f[1] + b[8] * f[2];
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

std::span<const TruthQuantity> truth_quantities() {
    return kQuantities;
}

std::optional<double> truth_value(const TruthState& s, std::string_view name) {
    for (const auto& q : kQuantities)
        if (q.name == name) return q.get(s);
    return std::nullopt;
}

}  // namespace hilgate::models
