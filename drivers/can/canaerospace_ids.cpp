// The CANaerospace standard identifier table for flight state (normal operation data, spec 1.7 section 7),
// ids 300-339 and 1036-1074. Units are the bus's; to_si converts to hilgate's SI (angles stay in degrees).
// Ids, meanings and units checked against libcanaerospace's param_id/nod_default.h (made from the spec's table).
#include <algorithm>

#include "drivers/can/canaerospace.hpp"

namespace hilgate::canas {

namespace {
constexpr double kG = 9.80665;  // m/s^2 per g (standard gravity)
constexpr double kHpa = 100.0;  // Pa per hPa

constexpr std::array kParameters{
    Parameter{300, "body_longitudinal_acceleration", "g", kG, "m/s^2"},
    Parameter{301, "body_lateral_acceleration", "g", kG, "m/s^2"},
    Parameter{302, "body_normal_acceleration", "g", kG, "m/s^2"},
    Parameter{303, "body_pitch_rate", "deg/s", 1, "deg/s"},
    Parameter{304, "body_roll_rate", "deg/s", 1, "deg/s"},
    Parameter{305, "body_yaw_rate", "deg/s", 1, "deg/s"},
    Parameter{306, "rudder_position", "deg", 1, "deg"},
    Parameter{307, "stabilizer_position", "deg", 1, "deg"},
    Parameter{308, "elevator_position", "deg", 1, "deg"},
    Parameter{309, "left_aileron_position", "deg", 1, "deg"},
    Parameter{310, "right_aileron_position", "deg", 1, "deg"},
    Parameter{311, "body_pitch_angle", "deg", 1, "deg"},
    Parameter{312, "body_roll_angle", "deg", 1, "deg"},
    Parameter{313, "body_sideslip", "deg", 1, "deg"},
    Parameter{314, "altitude_rate", "m/s", 1, "m/s"},
    Parameter{315, "indicated_airspeed", "m/s", 1, "m/s"},
    Parameter{316, "true_airspeed", "m/s", 1, "m/s"},
    Parameter{317, "calibrated_airspeed", "m/s", 1, "m/s"},
    Parameter{318, "mach_number", "Mach", 1, "1"},
    Parameter{319, "baro_correction", "hPa", kHpa, "Pa"},
    Parameter{320, "baro_corrected_altitude", "m", 1, "m"},
    Parameter{321, "heading_angle", "deg", 1, "deg"},
    Parameter{322, "standard_altitude", "m", 1, "m"},
    Parameter{323, "total_air_temperature", "K", 1, "K"},
    Parameter{324, "static_air_temperature", "K", 1, "K"},
    Parameter{325, "differential_pressure", "hPa", kHpa, "Pa"},
    Parameter{326, "static_pressure", "hPa", kHpa, "Pa"},
    Parameter{327, "heading_rate", "deg/s", 1, "deg/s"},
    Parameter{328, "port_side_angle_of_attack", "deg", 1, "deg"},
    Parameter{329, "starboard_side_angle_of_attack", "deg", 1, "deg"},
    Parameter{330, "density_altitude", "m", 1, "m"},
    Parameter{331, "turn_coordination_rate", "deg/s", 1, "deg/s"},
    Parameter{332, "true_altitude", "m", 1, "m"},
    Parameter{333, "wind_speed", "m/s", 1, "m/s"},
    Parameter{334, "wind_direction", "deg", 1, "deg"},
    Parameter{335, "outside_air_temperature", "K", 1, "K"},
    Parameter{336, "body_normal_velocity", "m/s", 1, "m/s"},
    Parameter{337, "body_longitudinal_velocity", "m/s", 1, "m/s"},
    Parameter{338, "body_lateral_velocity", "m/s", 1, "m/s"},
    Parameter{339, "total_pressure", "hPa", kHpa, "Pa"},
    Parameter{1036, "gps_aircraft_latitude", "deg", 1, "deg"},
    Parameter{1037, "gps_aircraft_longitude", "deg", 1, "deg"},
    Parameter{1038, "gps_aircraft_height_above_ellipsoid", "m", 1, "m"},
    Parameter{1039, "gps_ground_speed", "m/s", 1, "m/s"},
    Parameter{1040, "gps_true_track", "deg", 1, "deg"},
    Parameter{1041, "gps_magnetic_track", "deg", 1, "deg"},
    Parameter{1042, "gps_cross_track_error", "m", 1, "m"},
    Parameter{1043, "gps_track_error_angle", "deg", 1, "deg"},
    Parameter{1044, "gps_glideslope_deviation", "m", 1, "m"},
    Parameter{1045, "gps_predicted_raim", "1", 1, "1"},
    Parameter{1046, "gps_vertical_figure_of_merit", "m", 1, "m"},
    Parameter{1047, "gps_horizontal_figure_of_merit", "m", 1, "m"},
    Parameter{1048, "gps_mode_of_operation", "1", 1, "1"},
    Parameter{1049, "ins_aircraft_latitude", "deg", 1, "deg"},
    Parameter{1050, "ins_aircraft_longitude", "deg", 1, "deg"},
    Parameter{1051, "ins_aircraft_height_above_ellipsoid", "m", 1, "m"},
    Parameter{1052, "ins_ground_speed", "m/s", 1, "m/s"},
    Parameter{1053, "ins_true_track", "deg", 1, "deg"},
    Parameter{1054, "ins_magnetic_track", "deg", 1, "deg"},
    Parameter{1055, "ins_cross_track_error", "m", 1, "m"},
    Parameter{1056, "ins_track_error_angle", "deg", 1, "deg"},
    Parameter{1057, "ins_vertical_figure_of_merit", "m", 1, "m"},
    Parameter{1058, "ins_horizontal_figure_of_merit", "m", 1, "m"},
    Parameter{1059, "aux_nav_aircraft_latitude", "deg", 1, "deg"},
    Parameter{1060, "aux_nav_aircraft_longitude", "deg", 1, "deg"},
    Parameter{1061, "aux_nav_aircraft_height_above_ellipsoid", "m", 1, "m"},
    Parameter{1062, "aux_nav_ground_speed", "m/s", 1, "m/s"},
    Parameter{1063, "aux_nav_true_track", "deg", 1, "deg"},
    Parameter{1064, "aux_nav_magnetic_track", "deg", 1, "deg"},
    Parameter{1065, "aux_nav_cross_track_error", "m", 1, "m"},
    Parameter{1066, "aux_nav_track_error_angle", "deg", 1, "deg"},
    Parameter{1067, "aux_nav_vertical_figure_of_merit", "m", 1, "m"},
    Parameter{1068, "aux_nav_horizontal_figure_of_merit", "m", 1, "m"},
    Parameter{1069, "magnetic_heading", "deg", 1, "deg"},
    Parameter{1070, "radio_height", "m", 1, "m"},
    Parameter{1071, "dme_1_distance", "m", 1, "m"},
    Parameter{1072, "dme_2_distance", "m", 1, "m"},
    Parameter{1073, "dme_3_distance", "m", 1, "m"},
    Parameter{1074, "dme_4_distance", "m", 1, "m"},
};
static_assert(std::is_sorted(kParameters.begin(), kParameters.end(),
                             [](const Parameter& a, const Parameter& b) { return a.id < b.id; }));
}  // namespace

std::span<const Parameter> standard_parameters() {
    return kParameters;
}

const Parameter* find_parameter(std::uint16_t id) {
    auto it = std::lower_bound(kParameters.begin(), kParameters.end(), id,
                               [](const Parameter& p, std::uint16_t v) { return p.id < v; });
    return it != kParameters.end() && it->id == id ? &*it : nullptr;
}

}  // namespace hilgate::canas
