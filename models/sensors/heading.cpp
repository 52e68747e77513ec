// Seed 3.2: the heading system in gyro semi-compass mode and in gyro-magnetic mode.
#include "models/sensors/heading.hpp"

#include <algorithm>
#include <array>

#include "models/errors/processes.hpp"
#include "models/sensors/channel.hpp"
#include "models/sensors/factories.hpp"
#include "models/truth/memo.hpp"

namespace hilgate::models {
namespace {
using wgs84::kDeg;
constexpr double kRad2Deg = 1.0 / kDeg;
constexpr double kDegPerHour = kDeg / 3600.0;

// clang-format off
constexpr std::array kHeadingParams{
    ParamInfo{"magnetic", 0.0, "0 = gyro semi-compass (true heading), 1 = gyro-magnetic compass (magnetic heading)"},
    ParamInfo{"compensator_latitude_deg", 50.4, "latitude set in the Earth-rate compensator, deg"},
    ParamInfo{"initial_error_sigma_deg", 0.5, "heading error at alignment, deg"},
    ParamInfo{"drift_sigma_degph", 1.0, "constant part of the gyro drift (random per run), deg/h"},
    ParamInfo{"drift_markov_sigma_degph", 0.3, "fluctuating part of the drift (Gauss-Markov), deg/h"},
    ParamInfo{"drift_markov_tau_s", 120.0, "correlation time of the drift fluctuation, s"},
    ParamInfo{"correction_time_s", 100.0, "magnetic mode: slaving time constant of the correction characteristic, s"},
    ParamInfo{"correction_limit_degps", 0.05, "magnetic mode: saturation of the correction rate, deg/s"},
    ParamInfo{"magnetic_bias_sigma_deg", 1.0, "magnetic mode: residual deviation of the magnetic sensor, deg"},
    ParamInfo{"magnetic_noise_sigma_deg", 0.5, "magnetic mode: fluctuation of the magnetic sensor (Gauss-Markov), deg"},
    ParamInfo{"magnetic_noise_tau_s", 10.0, "magnetic mode: its correlation time, s"},
};
// clang-format on

class HeadingSystem final : public SensorModel {
  public:
    HeadingSystem(const Params& p, std::uint64_t seed)
        : rng_(seed),
          magnetic_(param(p, "magnetic") != 0.0),
          sin_compensator_lat_(std::sin(param(p, "compensator_latitude_deg") * kDeg)),
          s0_(param(p, "initial_error_sigma_deg") * kDeg),
          sc_(param(p, "drift_sigma_degph") * kDegPerHour),
          drift_markov_(param(p, "drift_markov_sigma_degph") * kDegPerHour, param(p, "drift_markov_tau_s")),
          tc_(param(p, "correction_time_s")),
          limit_(param(p, "correction_limit_degps") * kDeg),
          smb_(param(p, "magnetic_bias_sigma_deg") * kDeg),
          mag_markov_(param(p, "magnetic_noise_sigma_deg") * kDeg, param(p, "magnetic_noise_tau_s")) {
        initial_ = rng_.normal(s0_);
        drift_const_ = rng_.normal(sc_);
        mag_bias_ = rng_.normal(smb_);
        error_ = initial_;
        outputs_ = {{"heading_deg", "deg"}};
    }
    const std::vector<OutputInfo>& outputs() const override { return outputs_; }

    void step(const TruthState& s, double dt_s) override {
        const double sin_lat = -s.ecef_to_ned[8];
        const double lon_rate =
            s.v_east_mps /
            ((wgs84::prime_vertical_radius_from_sin_m(sin_lat) + s.height_m) * s.ecef_to_ned[2]);
        const double methodical =
            heading::methodical_rate_from_sin_radps(sin_lat, lon_rate, sin_compensator_lat_);
        // heading::cardan_error_rad, its arc tangent remembered: heading and roll hold outside turns.
        const double cardan =
            wgs84::wrap_pi(cardan_atan_(s.sin_heading * s.cos_roll, s.cos_heading) - s.heading_rad);
        const double drift = drift_const_ + drift_markov_.step(dt_s, rng_);
        if (started_) {
            elapsed_s_ += dt_s;
            if (magnetic_) {
                const double sensor_error = mag_bias_ + mag_markov_.step(dt_s, rng_);
                error_ += (drift + methodical - correction(error_ + cardan - sensor_error)) * dt_s;
                ref_error_ += (methodical - correction(ref_error_ + cardan)) * dt_s;
            } else {
                error_ += (drift + methodical) * dt_s;
                ref_error_ += methodical * dt_s;
            }
        }
        started_ = true;
        const double base = magnetic_ ? s.magnetic_heading_rad : s.heading_rad;
        expected_deg_ = wgs84::wrap_360((base + ref_error_ + cardan) * kRad2Deg);
        output_deg_ = wgs84::wrap_360((base + error_ + cardan) * kRad2Deg);
    }

    Reference reference(std::size_t) const override {
        const double t = elapsed_s_;
        double var = 0.0;
        if (magnetic_) {
            // Linear slaving: the gyro error follows the magnetic error through a lag of tc; drift gives
            // drift*tc.
            const double decay = std::exp(-t / tc_);
            const double tau = mag_markov_.tau_s();
            var = sq(s0_ * decay) + sq(smb_ * (1 - decay)) + sq(mag_markov_.sigma()) * tau / (tau + tc_) +
                  sq(sc_ * tc_ * (1 - decay)) +
                  sq(drift_markov_.sigma() * tc_) * drift_markov_.tau_s() / (drift_markov_.tau_s() + tc_);
        } else {
            var = sq(s0_) + sq(sc_ * t) +
                  sq(integrated_markov_sigma(drift_markov_.sigma(), drift_markov_.tau_s(), t));
        }
        return {expected_deg_, std::sqrt(var) * kRad2Deg};
    }
    double realisation(std::size_t) const override { return output_deg_; }

  private:
    static double sq(double x) { return x * x; }
    double correction(double difference) const {
        return std::clamp(wgs84::wrap_pi(difference) / tc_, -limit_, limit_);
    }

    Rng rng_;
    bool magnetic_;
    double sin_compensator_lat_, s0_, sc_;
    GaussMarkov drift_markov_;
    double tc_, limit_, smb_;
    GaussMarkov mag_markov_;
    Memo2<atan2_rad> cardan_atan_;
    double initial_ = 0.0, drift_const_ = 0.0, mag_bias_ = 0.0, error_ = 0.0, ref_error_ = 0.0;
    double elapsed_s_ = 0.0, expected_deg_ = 0.0, output_deg_ = 0.0;
    bool started_ = false;
    std::vector<OutputInfo> outputs_;
};

}  // namespace

namespace detail {
const SensorTypeInfo& heading_type() {
    static const SensorTypeInfo info{
        "heading",
        "heading system (3.2): gyro semi-compass (Earth-rate, cardan, drift) or gyro-magnetic (slaved) mode",
        kHeadingParams, [](const Params& p, std::uint64_t seed) -> std::unique_ptr<SensorModel> {
            return std::make_unique<HeadingSystem>(p, seed);
        }};
    return info;
}
}  // namespace detail

}  // namespace hilgate::models
