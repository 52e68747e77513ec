#pragma once
// Truth from the bench: what a stimulus device measured it applied (a test set's pressures, a rate table's
// position), or what a reference instrument reads, put in place of the profile's values. The derived quantities
// follow, so the models see one consistent state: static pressure and pressure altitude, Mach and TAS from CAS
// at that pressure, the attitude's sines and rotation.
#include <cstdint>
#include <span>
#include <string_view>

#include "models/truth/truth_state.hpp"

namespace hilgate::models {

enum class BenchQuantity : std::uint8_t {
    pressure_altitude_m,
    static_pressure_pa,
    cas_mps,
    vertical_speed_mps,
    heading_deg,
    pitch_deg,
    roll_deg,
};
// The truth name as in truth_quantities() ("pressure_altitude_m"); false for one the bench cannot set.
bool parse_bench_quantity(std::string_view name, BenchQuantity& out);
std::string_view bench_quantities_text();  // for error messages

struct BenchValue {
    BenchQuantity quantity;
    double value;  // in the truth name's unit (m, Pa, m/s, deg)
};
void apply_bench_truth(TruthState& s, std::span<const BenchValue> values);

// The attitude's sines, the NED -> body rotation and the body rates from heading, pitch and roll (also used by
// complete_truth).
void fill_attitude(TruthState& s, double sin_heading, double cos_heading, double sin_pitch, double cos_pitch,
                   double sin_roll, double cos_roll);

}  // namespace hilgate::models
