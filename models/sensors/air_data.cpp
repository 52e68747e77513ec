// Seed 3.3 (air data system), 3.10 (barometric altimeter), 3.11 (radio altimeter).
#include <array>
#include <cmath>

#include "models/sensors/channel.hpp"
#include "models/sensors/factories.hpp"
#include "models/truth/atmosphere.hpp"

namespace hilgate::models {
namespace {

// clang-format off
constexpr std::array kAirDataParams{
    ParamInfo{"altitude_omega_radps", 12.5, "natural frequency of the H_a channel, 1/s (seed: 10..15)"},
    ParamInfo{"altitude_zeta", 0.75, "damping of the H_a channel (seed: 0.7..0.8)"},
    ParamInfo{"altitude_bias_sigma_m", 5.0, "static error of H_a (random constant), m"},
    ParamInfo{"altitude_noise_sigma_m", 1.5, "pressure-pulsation error of H_a at the output, m"},
    ParamInfo{"cas_omega_radps", 12.5, "natural frequency of the V_pr (indicated/calibrated) channel, 1/s"},
    ParamInfo{"cas_zeta", 0.75, "damping of the V_pr channel"},
    ParamInfo{"cas_bias_sigma_mps", 1.0, "static error of V_pr, m/s"},
    ParamInfo{"cas_noise_sigma_mps", 0.3, "fluctuation of V_pr at the output, m/s"},
    ParamInfo{"mach_omega_radps", 4.0, "natural frequency of the M and V channels at sea level, zero Mach, 1/s"},
    ParamInfo{"mach_zeta", 0.6, "damping of the M and V channels at sea level"},
    ParamInfo{"omega_pressure_exponent", 0.5, "omega scales with (p/p0)^k (inertia of the pressure lines)"},
    ParamInfo{"zeta_pressure_exponent", -0.25, "zeta scales with (p/p0)^k"},
    ParamInfo{"omega_mach_gain", 0.5, "omega scales with (1 + gain*M)"},
    ParamInfo{"mach_bias_sigma", 0.003, "static error of M"},
    ParamInfo{"mach_noise_sigma", 0.001, "fluctuation of M at the output"},
    ParamInfo{"tas_bias_sigma_mps", 1.5, "static error of V (true airspeed), m/s"},
    ParamInfo{"tas_noise_sigma_mps", 0.4, "fluctuation of V at the output, m/s"},
};

constexpr std::array kBaroParams{
    ParamInfo{"reference_pressure_pa", 101325.0, "pressure set on the altimeter (101325 = standard, QFE = height above the field), Pa"},
    ParamInfo{"time_constant_s", 0.5, "T_bv at sea level (inertia of the static line), s"},
    ParamInfo{"time_constant_pressure_exponent", 1.0, "T_bv scales with (p0/p)^k, so it grows with altitude"},
    ParamInfo{"sigma_h0_m", 3.0, "sigma_H at H_a = 0 (sigma_H = sigma_H0 + a*H_a + b*H_a^2, H_a in km), m"},
    ParamInfo{"sigma_a_m_per_km", 0.8, "coefficient a of sigma_H, m/km"},
    ParamInfo{"sigma_b_m_per_km2", 0.05, "coefficient b of sigma_H, m/km^2"},
    ParamInfo{"bias_sigma_m", 8.0, "constant error (random per run or per interval), m"},
    ParamInfo{"bias_interval_s", 0.0, "redraw interval of the constant error, s (0 = once per run)"},
    ParamInfo{"markov_sigma_m", 3.0, "low-frequency error (Gauss-Markov), m"},
    ParamInfo{"markov_tau_s", 600.0, "correlation time of the low-frequency error, s"},
};

constexpr std::array kRadioAltParams{
    ParamInfo{"time_constant_s", 0.1, "T_rv of the continuous form, s"},
    ParamInfo{"pulse_rate_hz", 0.0, "> 0 selects the pulse-timing (discrete) form at this reflected-pulse rate, Hz"},
    ParamInfo{"bias_sigma_m", 0.3, "slowly varying error, constant part, m"},
    ParamInfo{"bias_percent", 1.0, "slowly varying error proportional to height, percent"},
    ParamInfo{"bias_interval_s", 0.0, "redraw interval of the constant error, s (0 = once per run)"},
    ParamInfo{"noise_sigma_m", 0.2, "fluctuation at the output, m"},
    ParamInfo{"noise_percent", 0.5, "fluctuation proportional to height, percent"},
    ParamInfo{"max_height_m", 1500.0, "above this height the output is unavailable, m"},
};
// clang-format on

ChannelDynamics second_order(double omega, double zeta) {
    ChannelDynamics d;
    d.kind = LinkKind::second_order;
    d.omega_radps = omega;
    d.zeta = zeta;
    return d;
}

class AirData final : public ChannelSensor {
  public:
    AirData(const Params& p, std::uint64_t seed)
        : mach_omega_(param(p, "mach_omega_radps")),
          mach_zeta_(param(p, "mach_zeta")),
          k_omega_(param(p, "omega_pressure_exponent")),
          k_zeta_(param(p, "zeta_pressure_exponent")),
          mach_gain_(param(p, "omega_mach_gain")) {
        add_output("pressure_altitude_m", "m",
                   Channel(channel_errors(p, "altitude_", "_m"),
                           second_order(param(p, "altitude_omega_radps"), param(p, "altitude_zeta")),
                           Wrap::none, mix_seed(seed, 1)));
        add_output("cas_mps", "m/s",
                   Channel(channel_errors(p, "cas_", "_mps"),
                           second_order(param(p, "cas_omega_radps"), param(p, "cas_zeta")), Wrap::none,
                           mix_seed(seed, 2)));
        add_output("mach", "1",
                   Channel(channel_errors(p, "mach_", ""), second_order(mach_omega_, mach_zeta_), Wrap::none,
                           mix_seed(seed, 3)));
        add_output("tas_mps", "m/s",
                   Channel(channel_errors(p, "tas_", "_mps"), second_order(mach_omega_, mach_zeta_),
                           Wrap::none, mix_seed(seed, 4)));
    }
    void step(const TruthState& s, double dt_s) override {
        // The slow channels' dynamics follow altitude and speed; re-derived only on a 1 % change.
        const double ratio = s.static_pressure_pa / isa::kP0_pa;
        if (std::abs(ratio - ratio_now_) > 0.002 || std::abs(s.mach - mach_now_) > 0.005) {
            ratio_now_ = ratio;
            mach_now_ = s.mach;
            const double omega = mach_omega_ * std::pow(ratio, k_omega_) * (1.0 + mach_gain_ * s.mach);
            const double zeta = mach_zeta_ * std::pow(ratio, k_zeta_);
            if (std::abs(omega - omega_now_) > 0.01 * omega_now_ ||
                std::abs(zeta - zeta_now_) > 0.01 * zeta_now_) {
                omega_now_ = omega;
                zeta_now_ = zeta;
                channels_[2].set_second_order(omega, zeta);
                channels_[3].set_second_order(omega, zeta);
            }
        }
        channels_[0].step(s.pressure_altitude_m, dt_s);
        channels_[1].step(s.cas_mps, dt_s);
        channels_[2].step(s.mach, dt_s);
        channels_[3].step(s.tas_mps, dt_s);
    }

  private:
    double mach_omega_, mach_zeta_, k_omega_, k_zeta_, mach_gain_;
    double omega_now_ = 0.0, zeta_now_ = 0.0, ratio_now_ = -1.0, mach_now_ = -1.0;
};

class BaroAltimeter final : public ChannelSensor {
  public:
    BaroAltimeter(const Params& p, std::uint64_t seed)
        : reference_altitude_m_(isa::pressure_altitude_m(param(p, "reference_pressure_pa"))),
          t0_(param(p, "time_constant_s")),
          k_(param(p, "time_constant_pressure_exponent")),
          s0_(param(p, "sigma_h0_m")),
          a_(param(p, "sigma_a_m_per_km")),
          b_(param(p, "sigma_b_m_per_km2")) {
        ChannelDynamics d;
        d.kind = LinkKind::first_order;
        d.time_constant_s = t0_;
        add_output("altitude_m", "m", Channel(channel_errors(p, "", "_m"), d, Wrap::none, mix_seed(seed, 1)));
    }
    void step(const TruthState& s, double dt_s) override {
        const double h_km = s.pressure_altitude_m / 1000.0;
        channels_[0].set_noise_sigma(s0_ + a_ * h_km + b_ * h_km * h_km);
        if (std::abs(s.static_pressure_pa - p_now_) > 0.002 * p_now_) {
            p_now_ = s.static_pressure_pa;
            const double t = t0_ * std::pow(isa::kP0_pa / s.static_pressure_pa, k_);
            if (std::abs(t - t_now_) > 0.01 * t_now_) {
                t_now_ = t;
                channels_[0].set_time_constant(t);
            }
        }
        channels_[0].step(s.pressure_altitude_m - reference_altitude_m_, dt_s);
    }

  private:
    double reference_altitude_m_, t0_, k_, s0_, a_, b_;
    double t_now_ = 0.0, p_now_ = 0.0;
};

class RadioAltimeter final : public ChannelSensor {
  public:
    RadioAltimeter(const Params& p, std::uint64_t seed) : max_height_m_(param(p, "max_height_m")) {
        add_output("height_m", "m",
                   Channel(channel_errors(p, "", "_m"),
                           lag_or_pulse(param(p, "time_constant_s"), param(p, "pulse_rate_hz")), Wrap::none,
                           mix_seed(seed, 1)));
    }
    void step(const TruthState& s, double dt_s) override {
        channels_[0].step(s.height_above_terrain_m, dt_s);
        available_[0] = s.height_above_terrain_m >= 0.0 && s.height_above_terrain_m <= max_height_m_;
    }

  private:
    double max_height_m_;
};

}  // namespace

namespace detail {
const SensorTypeInfo& air_data_type() {
    static const SensorTypeInfo info{
        "air_data",
        "air data system (3.3): H_a and V_pr second-order channels, M and V with altitude/speed dynamics",
        kAirDataParams, [](const Params& p, std::uint64_t seed) -> std::unique_ptr<SensorModel> {
            return std::make_unique<AirData>(p, seed);
        }};
    return info;
}
const SensorTypeInfo& baro_altimeter_type() {
    static const SensorTypeInfo info{
        "baro_altimeter",
        "barometric altimeter (3.10): first-order lag, sigma_H = sigma_H0 + a*H_a + b*H_a^2", kBaroParams,
        [](const Params& p, std::uint64_t seed) -> std::unique_ptr<SensorModel> {
            return std::make_unique<BaroAltimeter>(p, seed);
        }};
    return info;
}
const SensorTypeInfo& radio_altimeter_type() {
    static const SensorTypeInfo info{
        "radio_altimeter",
        "radio altimeter (3.11): height above terrain, continuous lag or discrete pulse form",
        kRadioAltParams, [](const Params& p, std::uint64_t seed) -> std::unique_ptr<SensorModel> {
            return std::make_unique<RadioAltimeter>(p, seed);
        }};
    return info;
}
}  // namespace detail

}  // namespace hilgate::models
