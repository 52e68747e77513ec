// Seed 3.1: the INS. Full model: per horizontal channel an undamped Schuler loop driven by accelerometer
// errors, gyro drifts and initial errors, the azimuth error coupled through the cross acceleration;
// discretised exactly for inputs held over a step. Simplified model: constant errors per estimation interval.
#include <array>
#include <cmath>

#include "models/errors/processes.hpp"
#include "models/sensors/channel.hpp"
#include "models/sensors/factories.hpp"
#include "models/sensors/nav_truth.hpp"
#include "models/truth/wgs84.hpp"

namespace hilgate::models {
namespace {
using wgs84::kDeg;
constexpr double kRad2Deg = 1.0 / kDeg;
constexpr double kDegPerHour = kDeg / 3600.0;

// clang-format off
constexpr std::array kInsParams{
    ParamInfo{"simplified", 0.0, "1 = simplified model (constant errors per estimation interval), 0 = full Schuler model"},
    ParamInfo{"accel_bias_sigma_mps2", 5e-4, "full: accelerometer error (random constant per run), m/s^2"},
    ParamInfo{"gyro_drift_sigma_degph", 0.01, "full: horizontal gyro drift (random constant), deg/h"},
    ParamInfo{"azimuth_drift_sigma_degph", 0.01, "full: azimuth gyro drift (random constant), deg/h"},
    ParamInfo{"initial_position_sigma_m", 30.0, "full: initial position error per axis, m"},
    ParamInfo{"initial_velocity_sigma_mps", 0.1, "full: initial velocity error per axis, m/s"},
    ParamInfo{"initial_tilt_sigma_deg", 0.005, "full: initial platform tilt per axis, deg"},
    ParamInfo{"initial_azimuth_sigma_deg", 0.05, "full: initial azimuth error, deg"},
    ParamInfo{"position_sigma_m", 500.0, "simplified: position error per axis (x north, z east), m"},
    ParamInfo{"heading_sigma_deg", 0.1, "simplified: heading error, deg"},
    ParamInfo{"pitch_sigma_deg", 0.05, "simplified: pitch error, deg"},
    ParamInfo{"roll_sigma_deg", 0.05, "simplified: roll error, deg"},
    ParamInfo{"interval_s", 600.0, "simplified: estimation interval after which the constants are redrawn, s"},
};
// clang-format on

// One horizontal error channel: position p, velocity v, tilt phi.
struct SchulerChannel {
    double p = 0.0, v = 0.0, phi = 0.0;
    double accel_bias = 0.0, drift = 0.0;
};

class FullIns final : public SensorModel {
  public:
    FullIns(const Params& p, std::uint64_t seed) : rng_(seed) {
        sa_ = param(p, "accel_bias_sigma_mps2");
        sg_ = param(p, "gyro_drift_sigma_degph") * kDegPerHour;
        saz_ = param(p, "azimuth_drift_sigma_degph") * kDegPerHour;
        sp0_ = param(p, "initial_position_sigma_m");
        sv0_ = param(p, "initial_velocity_sigma_mps");
        sphi0_ = param(p, "initial_tilt_sigma_deg") * kDeg;
        spsi0_ = param(p, "initial_azimuth_sigma_deg") * kDeg;
        for (auto* c : {&north_, &east_}) {
            c->p = rng_.normal(sp0_);
            c->v = rng_.normal(sv0_);
            c->phi = rng_.normal(sphi0_);
            c->accel_bias = rng_.normal(sa_);
            c->drift = rng_.normal(sg_);
        }
        psi_ = rng_.normal(spsi0_);
        azimuth_drift_ = rng_.normal(saz_);
        outputs_ = {{"latitude_deg", "deg"},      {"longitude_deg", "deg"}, {"velocity_north_mps", "m/s"},
                    {"velocity_east_mps", "m/s"}, {"heading_deg", "deg"},   {"pitch_deg", "deg"},
                    {"roll_deg", "deg"}};
    }
    const std::vector<OutputInfo>& outputs() const override { return outputs_; }

    void step(const TruthState& s, double dt_s) override {
        const double sin_lat = -s.ecef_to_ned[8];
        const double r = std::sqrt(wgs84::meridian_radius_from_sin_m(sin_lat) *
                                   wgs84::prime_vertical_radius_from_sin_m(sin_lat)) +
                         s.height_m;
        const double g = wgs84::normal_gravity_from_sin_mps2(sin_lat, s.height_m);
        const double nu = std::sqrt(g / r);
        if (started_) {
            if (dt_s != dt_cached_ || std::abs(nu - nu_) > 1e-6 * nu_) {
                dt_cached_ = dt_s;
                nu_ = nu;
                c_ = std::cos(nu * dt_s);
                s_ = std::sin(nu * dt_s);
            }
            const double psi0 = psi_;
            psi_ += azimuth_drift_ * dt_s;
            // The azimuth error turns the cross acceleration into the channel (mid-step azimuth).
            const double psi_mid = 0.5 * (psi0 + psi_);
            advance(north_, north_.accel_bias + psi_mid * s.a_east_mps2, r, g, dt_s);
            advance(east_, east_.accel_bias - psi_mid * s.a_north_mps2, r, g, dt_s);
            elapsed_s_ += dt_s;
        }
        started_ = true;
        truth_ = detail::NavTruth(s);
        r_ = r;
        g_ = g;
        nu_ = nu;
    }

    Reference reference(std::size_t i) const override {
        const double t = elapsed_s_;
        const double c = std::cos(nu_ * t), sn = std::sin(nu_ * t);
        const double nu2 = nu_ * nu_;
        const double sp = std::sqrt(sq(sp0_) + sq(sn / nu_ * sv0_) + sq(g_ * (1 - c) / nu2 * sphi0_) +
                                    sq((1 - c) / nu2 * sa_) + sq(r_ * (t - sn / nu_) * sg_));
        const double sv = std::sqrt(sq(c * sv0_) + sq(g_ * sn / nu_ * sphi0_) + sq(sn / nu_ * sa_) +
                                    sq(r_ * (1 - c) * sg_));
        const double sphi = std::sqrt(sq(c * sphi0_) + sq(nu_ * sn / g_ * sv0_) + sq((1 - c) / g_ * sa_) +
                                      sq(r_ * nu_ * sn / g_ * sg_));
        const double spsi = std::sqrt(sq(spsi0_) + sq(t * saz_));
        const detail::NavTruth& s = truth_;
        switch (i) {
            case 0:
                return {s.lat_rad * kRad2Deg, sp / s.north_radius_m() * kRad2Deg};
            case 1:
                return {s.lon_rad * kRad2Deg, sp / s.east_radius_m() * kRad2Deg};
            case 2:
                return {s.v_north_mps, sv};
            case 3:
                return {s.v_east_mps, sv};
            case 4:
                return {wgs84::wrap_360(s.heading_rad * kRad2Deg), spsi * kRad2Deg};
            case 5:
                return {s.pitch_rad * kRad2Deg, sphi * kRad2Deg};
            default:
                return {s.roll_rad * kRad2Deg, sphi * kRad2Deg};
        }
    }

    double realisation(std::size_t i) const override {
        const detail::NavTruth& s = truth_;
        const double cp = s.cos_heading, sp = s.sin_heading;
        switch (i) {
            case 0:
                return (s.lat_rad + north_.p / s.north_radius_m()) * kRad2Deg;
            case 1:
                return (s.lon_rad + east_.p / s.east_radius_m()) * kRad2Deg;
            case 2:
                return s.v_north_mps + north_.v;
            case 3:
                return s.v_east_mps + east_.v;
            case 4:
                return wgs84::wrap_360((s.heading_rad + psi_) * kRad2Deg);
            case 5:
                return (s.pitch_rad + north_.phi * cp + east_.phi * sp) * kRad2Deg;
            default:
                return (s.roll_rad - north_.phi * sp + east_.phi * cp) * kRad2Deg;
        }
    }

  private:
    static double sq(double x) { return x * x; }
    // Exact solution of v' = ua - g phi, phi' = v/R + ug, p' = v over dt for inputs held constant.
    void advance(SchulerChannel& ch, double ua, double r, double g, double dt) const {
        const double ug = ch.drift;
        const double k = ch.v + r * ug;
        const double m = ua - g * ch.phi;
        const double v = -r * ug + k * c_ + m / nu_ * s_;
        const double phi = ua * (1 - c_) / g + ch.phi * c_ + k * nu_ * s_ / g;
        ch.p += -r * ug * dt + k * s_ / nu_ + m * (1 - c_) / (nu_ * nu_);
        ch.v = v;
        ch.phi = phi;
    }

    Rng rng_;
    std::vector<OutputInfo> outputs_;
    SchulerChannel north_, east_;
    double psi_ = 0.0, azimuth_drift_ = 0.0;
    double sa_, sg_, saz_, sp0_, sv0_, sphi0_, spsi0_;
    double elapsed_s_ = 0.0, dt_cached_ = -1.0, nu_ = 1.24e-3, c_ = 1.0, s_ = 0.0, r_ = 6.371e6, g_ = 9.81;
    bool started_ = false;
    detail::NavTruth truth_;
};

class SimplifiedIns final : public ChannelSensor {
  public:
    SimplifiedIns(const Params& p, std::uint64_t seed) {
        const double interval = param(p, "interval_s");
        auto constant = [&](double sigma) {
            ChannelErrors e;
            e.bias_sigma = sigma;
            e.bias_interval_s = interval;
            return e;
        };
        const ChannelDynamics none;
        position_sigma_ = param(p, "position_sigma_m");
        add_output("latitude_deg", "deg", Channel(constant(1.0), none, Wrap::none, mix_seed(seed, 1)));
        add_output("longitude_deg", "deg", Channel(constant(1.0), none, Wrap::none, mix_seed(seed, 2)));
        add_output("heading_deg", "deg",
                   Channel(constant(param(p, "heading_sigma_deg")), none, Wrap::deg360, mix_seed(seed, 3)));
        add_output("pitch_deg", "deg",
                   Channel(constant(param(p, "pitch_sigma_deg")), none, Wrap::none, mix_seed(seed, 4)));
        add_output("roll_deg", "deg",
                   Channel(constant(param(p, "roll_sigma_deg")), none, Wrap::none, mix_seed(seed, 5)));
    }
    void step(const TruthState& s, double dt_s) override {
        // Position channels carry a unit constant scaled to metres -> degrees at the current latitude.
        m_deg_ = position_sigma_ / (wgs84::meridian_radius_m(s.lat_rad) + s.height_m) * kRad2Deg;
        e_deg_ = position_sigma_ /
                 ((wgs84::prime_vertical_radius_m(s.lat_rad) + s.height_m) * std::cos(s.lat_rad)) * kRad2Deg;
        lat_deg_ = s.lat_rad * kRad2Deg;
        lon_deg_ = s.lon_rad * kRad2Deg;
        channels_[0].step(0.0, dt_s);
        channels_[1].step(0.0, dt_s);
        channels_[2].step(s.heading_rad * kRad2Deg, dt_s);
        channels_[3].step(s.pitch_rad * kRad2Deg, dt_s);
        channels_[4].step(s.roll_rad * kRad2Deg, dt_s);
    }
    Reference reference(std::size_t i) const override {
        if (i == 0) return {lat_deg_, m_deg_};
        if (i == 1) return {lon_deg_, e_deg_};
        return channels_[i].reference();
    }
    double realisation(std::size_t i) const override {
        if (i == 0) return lat_deg_ + channels_[0].realisation() * m_deg_;
        if (i == 1) return lon_deg_ + channels_[1].realisation() * e_deg_;
        return channels_[i].realisation();
    }

  private:
    double position_sigma_ = 0.0, m_deg_ = 0.0, e_deg_ = 0.0, lat_deg_ = 0.0, lon_deg_ = 0.0;
};

std::unique_ptr<SensorModel> make_ins(const Params& p, std::uint64_t seed) {
    if (param(p, "simplified") != 0.0) return std::make_unique<SimplifiedIns>(p, seed);
    return std::make_unique<FullIns>(p, seed);
}

}  // namespace

namespace detail {
const SensorTypeInfo& ins_type() {
    static const SensorTypeInfo info{"ins",
                                     "inertial navigation system (3.1): full Schuler-loop error model or the "
                                     "simplified constant-error model",
                                     kInsParams, make_ins};
    return info;
}
}  // namespace detail

}  // namespace hilgate::models
