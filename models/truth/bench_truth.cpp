#include "models/truth/bench_truth.hpp"

#include <cmath>

#include "models/truth/atmosphere.hpp"
#include "models/truth/wgs84.hpp"

namespace hilgate::models {

namespace {
struct Name {
    std::string_view name;
    BenchQuantity quantity;
};
constexpr Name kNames[] = {
    {"pressure_altitude_m", BenchQuantity::pressure_altitude_m}, {"static_pressure_pa", BenchQuantity::static_pressure_pa},
    {"cas_mps", BenchQuantity::cas_mps},                         {"vertical_speed_mps", BenchQuantity::vertical_speed_mps},
    {"heading_deg", BenchQuantity::heading_deg},                 {"pitch_deg", BenchQuantity::pitch_deg},
    {"roll_deg", BenchQuantity::roll_deg},
};
using wgs84::kDeg;
}  // namespace

bool parse_bench_quantity(std::string_view name, BenchQuantity& out) {
    for (const auto& n : kNames)
        if (n.name == name) {
            out = n.quantity;
            return true;
        }
    return false;
}

std::string_view bench_quantities_text() {
    return "pressure_altitude_m, static_pressure_pa, cas_mps, vertical_speed_mps, heading_deg, pitch_deg, roll_deg";
}

void fill_attitude(TruthState& s, double sp, double cp, double st, double ct, double sr, double cr) {
    s.sin_heading = sp;
    s.cos_heading = cp;
    s.sin_pitch = st;
    s.cos_pitch = ct;
    s.sin_roll = sr;
    s.cos_roll = cr;
    s.ned_to_body = {ct * cp,
                     ct * sp,
                     -st,
                     sr * st * cp - cr * sp,
                     sr * st * sp + cr * cp,
                     sr * ct,
                     cr * st * cp + sr * sp,
                     cr * st * sp - sr * cp,
                     cr * ct};
    s.roll_rate_radps = s.roll_angle_rate_radps - s.heading_rate_radps * st;
    s.pitch_rate_radps = s.pitch_angle_rate_radps * cr + s.heading_rate_radps * ct * sr;
    s.yaw_rate_radps = -s.pitch_angle_rate_radps * sr + s.heading_rate_radps * ct * cr;
}

void apply_bench_truth(TruthState& s, std::span<const BenchValue> values) {
    bool air = false, attitude = false;
    const double isa_deviation_k = s.static_temperature_k - isa::temperature_k(s.pressure_altitude_m);
    for (const auto& v : values) {
        switch (v.quantity) {
            case BenchQuantity::pressure_altitude_m:
                s.pressure_altitude_m = v.value;
                s.static_pressure_pa = isa::pressure_pa(v.value);
                air = true;
                break;
            case BenchQuantity::static_pressure_pa:
                s.static_pressure_pa = v.value;
                s.pressure_altitude_m = isa::pressure_altitude_m(v.value);
                air = true;
                break;
            case BenchQuantity::cas_mps:
                s.cas_mps = v.value;
                air = true;
                break;
            case BenchQuantity::vertical_speed_mps: s.vertical_speed_mps = v.value; break;
            case BenchQuantity::heading_deg:
                s.heading_rad = wgs84::wrap_two_pi(v.value * kDeg);
                attitude = true;
                break;
            case BenchQuantity::pitch_deg:
                s.pitch_rad = v.value * kDeg;
                attitude = true;
                break;
            case BenchQuantity::roll_deg:
                s.roll_rad = v.value * kDeg;
                attitude = true;
                break;
        }
    }
    if (air) {
        s.static_temperature_k = isa::temperature_k(s.pressure_altitude_m) + isa_deviation_k;
        s.mach = isa::mach_from_impact_pressure(isa::impact_pressure_from_cas_pa(std::max(0.0, s.cas_mps)),
                                                s.static_pressure_pa);
        s.tas_mps = s.mach * isa::speed_of_sound_mps(s.static_temperature_k);
    }
    if (attitude) {
        fill_attitude(s, std::sin(s.heading_rad), std::cos(s.heading_rad), std::sin(s.pitch_rad),
                      std::cos(s.pitch_rad), std::sin(s.roll_rad), std::cos(s.roll_rad));
        s.drift_angle_rad = wgs84::wrap_pi(s.track_rad - s.heading_rad);
        s.magnetic_heading_rad = wgs84::wrap_two_pi(s.heading_rad - s.magnetic_variation_rad);
    }
}

}  // namespace hilgate::models
