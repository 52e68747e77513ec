// Seed 3.9: the GNSS receiver model. At each fix epoch: constellation, visible satellites above the mask,
// pseudoranges (clock bias, per-satellite slowly varying error, noise) and rates (clock drift, noise), the
// least-squares solution; between fixes the last fix's error is held on the moving truth.
#include <array>
#include <cmath>

#include "models/errors/processes.hpp"
#include "models/sensors/channel.hpp"
#include "models/sensors/factories.hpp"
#include "models/sensors/gnss.hpp"
#include "models/sensors/nav_truth.hpp"

namespace hilgate::models {
namespace {
using wgs84::kDeg;
constexpr double kRad2Deg = 1.0 / kDeg;
constexpr double kConstellationEpochUtc = 1767225600.0;  // 2026-01-01: keeps n*t well inside double precision

// clang-format off
constexpr std::array kGnssParams{
    ParamInfo{"satellites", 24.0, "satellites in the Walker constellation"},
    ParamInfo{"planes", 6.0, "orbital planes"},
    ParamInfo{"phasing", 1.0, "Walker phasing factor F"},
    ParamInfo{"inclination_deg", 55.0, "orbit inclination, deg"},
    ParamInfo{"orbit_radius_m", 26559700.0, "orbit radius, m"},
    ParamInfo{"elevation_mask_deg", 10.0, "satellites below this elevation are not used, deg"},
    ParamInfo{"pseudorange_noise_sigma_m", 3.0, "pseudorange fluctuation per epoch, m"},
    ParamInfo{"pseudorange_bias_sigma_m", 2.0, "slowly varying pseudorange error per satellite (Gauss-Markov), m"},
    ParamInfo{"pseudorange_bias_tau_s", 600.0, "its correlation time, s"},
    ParamInfo{"rate_noise_sigma_mps", 0.05, "pseudorange-rate fluctuation per epoch, m/s"},
    ParamInfo{"clock_bias_sigma_m", 1e5, "initial receiver clock bias c*dt (random per run), m"},
    ParamInfo{"clock_drift_sigma_mps", 1.0, "receiver clock drift (random constant per run), m/s"},
    ParamInfo{"fix_rate_hz", 1.0, "navigation solutions per second, Hz"},
};
// clang-format on

enum Out {
    kLat,
    kLon,
    kHeight,
    kVn,
    kVe,
    kVd,
    kGs,
    kTrack,
    kClock,
    kDrift,
    kPdop,
    kHdop,
    kVdop,
    kSats,
    kOutputs
};

class GnssReceiver final : public SensorModel {
  public:
    GnssReceiver(const Params& p, std::uint64_t seed)
        : rng_(seed),
          mask_(param(p, "elevation_mask_deg") * kDeg),
          noise_(param(p, "pseudorange_noise_sigma_m")),
          rate_noise_(param(p, "rate_noise_sigma_mps")),
          period_s_(1.0 / param(p, "fix_rate_hz")) {
        constellation_.satellites = static_cast<int>(param(p, "satellites"));
        constellation_.planes = static_cast<int>(param(p, "planes"));
        constellation_.phasing = static_cast<int>(param(p, "phasing"));
        constellation_.inclination_deg = param(p, "inclination_deg");
        constellation_.orbit_radius_m = param(p, "orbit_radius_m");
        if (constellation_.satellites < 1 || constellation_.planes < 1 ||
            constellation_.satellites % constellation_.planes != 0 ||
            constellation_.satellites > static_cast<int>(gnss::kMaxSatellites))
            throw std::invalid_argument("gnss: satellites must be a multiple of planes, at most 64");
        for (int i = 0; i < constellation_.satellites; ++i)
            bias_[static_cast<std::size_t>(i)] =
                GaussMarkov(param(p, "pseudorange_bias_sigma_m"), param(p, "pseudorange_bias_tau_s"));
        sigma_bias_ = param(p, "pseudorange_bias_sigma_m");
        clock_bias_ = rng_.normal(param(p, "clock_bias_sigma_m"));
        clock_drift_ = rng_.normal(param(p, "clock_drift_sigma_mps"));
        outputs_ = {{"latitude_deg", "deg"},
                    {"longitude_deg", "deg"},
                    {"height_m", "m"},
                    {"velocity_north_mps", "m/s"},
                    {"velocity_east_mps", "m/s"},
                    {"velocity_down_mps", "m/s"},
                    {"ground_speed_mps", "m/s"},
                    {"track_deg", "deg"},
                    {"clock_bias_m", "m"},
                    {"clock_drift_mps", "m/s"},
                    {"pdop", "1"},
                    {"hdop", "1"},
                    {"vdop", "1"},
                    {"satellites", "1"}};
    }
    const std::vector<OutputInfo>& outputs() const override { return outputs_; }

    void step(const TruthState& s, double dt_s) override {
        if (started_) clock_bias_ += clock_drift_ * dt_s;
        since_fix_s_ += dt_s;
        since_bias_s_ += dt_s;
        if (!started_ || since_fix_s_ >= period_s_) {
            // The slowly varying errors advance only when a fix needs them: exact for any interval.
            for (int i = 0; i < constellation_.satellites; ++i)
                bias_[static_cast<std::size_t>(i)].step(since_bias_s_, rng_);
            since_bias_s_ = 0.0;
            since_fix_s_ = started_ ? std::fmod(since_fix_s_, period_s_) : 0.0;
            fix(s);
        }
        started_ = true;
        truth_ = detail::NavTruth(s);
    }

    Reference reference(std::size_t i) const override {
        const detail::NavTruth& s = truth_;
        const double uere = std::sqrt(noise_ * noise_ + sigma_bias_ * sigma_bias_);
        const double m = s.north_radius_m();
        const double n = s.east_radius_m();
        const auto& c = sol_.cofactor_ned;
        const double gs_cof = 0.5 * (c[0] + c[4]);
        switch (i) {
            case kLat:
                return {s.lat_rad * kRad2Deg, uere * std::sqrt(c[0]) / m * kRad2Deg};
            case kLon:
                return {s.lon_rad * kRad2Deg, uere * std::sqrt(c[4]) / n * kRad2Deg};
            case kHeight:
                return {s.height_m, uere * std::sqrt(c[8])};
            case kVn:
                return {s.v_north_mps, rate_noise_ * std::sqrt(c[0])};
            case kVe:
                return {s.v_east_mps, rate_noise_ * std::sqrt(c[4])};
            case kVd:
                return {s.v_down_mps, rate_noise_ * std::sqrt(c[8])};
            case kGs:
                return {s.ground_speed_mps, rate_noise_ * std::sqrt(gs_cof)};
            case kTrack:
                return {s.track_rad * kRad2Deg,
                        rate_noise_ * std::sqrt(gs_cof) / std::max(s.ground_speed_mps, 0.1) * kRad2Deg};
            case kClock:
                return {clock_bias_, uere * sol_.tdop};
            case kDrift:
                return {clock_drift_, rate_noise_ * sol_.tdop};
            case kPdop:
                return {sol_.pdop, 0.0};
            case kHdop:
                return {sol_.hdop, 0.0};
            case kVdop:
                return {sol_.vdop, 0.0};
            default:
                return {static_cast<double>(visible_), 0.0};
        }
    }

    double realisation(std::size_t i) const override {
        const detail::NavTruth& s = truth_;
        switch (i) {
            case kLat:
                return (s.lat_rad + err_ned_[0] / s.north_radius_m()) * kRad2Deg;
            case kLon:
                return (s.lon_rad + err_ned_[1] / s.east_radius_m()) * kRad2Deg;
            case kHeight:
                return s.height_m - err_ned_[2];
            case kVn:
                return s.v_north_mps + verr_ned_[0];
            case kVe:
                return s.v_east_mps + verr_ned_[1];
            case kVd:
                return s.v_down_mps + verr_ned_[2];
            case kGs:
                return std::hypot(s.v_north_mps + verr_ned_[0], s.v_east_mps + verr_ned_[1]);
            case kTrack:
                return wgs84::wrap_360(std::atan2(s.v_east_mps + verr_ned_[1], s.v_north_mps + verr_ned_[0]) *
                                       kRad2Deg);
            case kClock:
                return sol_.clock_bias_m;
            case kDrift:
                return sol_.clock_drift_mps;
            case kPdop:
                return sol_.pdop;
            case kHdop:
                return sol_.hdop;
            case kVdop:
                return sol_.vdop;
            default:
                return static_cast<double>(visible_);
        }
    }
    bool available(std::size_t i) const override { return i == kSats || valid_; }

  private:
    void fix(const TruthState& s) {
        std::array<gnss::SatelliteState, gnss::kMaxSatellites> sats;
        const std::size_t n = constellation_.at(s.utc_s - kConstellationEpochUtc, sats);
        const wgs84::Geodetic here{s.lat_rad, s.lon_rad, s.height_m};
        const auto r = wgs84::ecef_from_geodetic(here);
        const auto v = wgs84::ecef_delta_from_ned(here, {s.v_north_mps, s.v_east_mps, s.v_down_mps});
        const auto rot = wgs84::ecef_to_ned_rotation(s.lat_rad, s.lon_rad);
        std::array<gnss::Observation, gnss::kMaxSatellites> obs;
        std::size_t m = 0;
        for (std::size_t k = 0; k < n; ++k) {
            const auto& sat = sats[k];
            const wgs84::Vec3 d{sat.position_m[0] - r[0], sat.position_m[1] - r[1], sat.position_m[2] - r[2]};
            const double down = rot[6] * d[0] + rot[7] * d[1] + rot[8] * d[2];
            const double range = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (std::asin(-down / range) < mask_) continue;
            double rate = 0.0;
            for (int j = 0; j < 3; ++j)
                rate += d[static_cast<std::size_t>(j)] *
                        (sat.velocity_mps[static_cast<std::size_t>(j)] - v[static_cast<std::size_t>(j)]);
            obs[m].position_m = sat.position_m;
            obs[m].velocity_mps = sat.velocity_mps;
            obs[m].pseudorange_m = range + clock_bias_ + bias_[k].value() + rng_.normal(noise_);
            obs[m].pseudorange_rate_mps = rate / range + clock_drift_ + rng_.normal(rate_noise_);
            obs[m].has_rate = true;
            ++m;
        }
        visible_ = m;
        const auto sol = gnss::solve(std::span(obs.data(), m), nullptr, r);
        valid_ = sol.has_value();
        if (!valid_) return;
        sol_ = *sol;
        const wgs84::Vec3 dr{sol_.position_m[0] - r[0], sol_.position_m[1] - r[1], sol_.position_m[2] - r[2]};
        const wgs84::Vec3 dv{sol_.velocity_mps[0] - v[0], sol_.velocity_mps[1] - v[1],
                             sol_.velocity_mps[2] - v[2]};
        err_ned_ = wgs84::ned_from_ecef_delta(here, dr);
        verr_ned_ = wgs84::ned_from_ecef_delta(here, dv);
    }

    Rng rng_;
    gnss::WalkerConstellation constellation_;
    std::array<GaussMarkov, gnss::kMaxSatellites> bias_{};
    double mask_, noise_, rate_noise_, period_s_, sigma_bias_ = 0.0;
    double clock_bias_ = 0.0, clock_drift_ = 0.0, since_fix_s_ = 0.0, since_bias_s_ = 0.0;
    bool started_ = false, valid_ = false;
    std::size_t visible_ = 0;
    gnss::Solution sol_;
    wgs84::Vec3 err_ned_{}, verr_ned_{};
    detail::NavTruth truth_;
    std::vector<OutputInfo> outputs_;
};

}  // namespace

namespace detail {
const SensorTypeInfo& gnss_type() {
    static const SensorTypeInfo info{"gnss",
                                     "satellite navigation (3.9): Walker constellation, pseudoranges and "
                                     "rates, least-squares fix with DOPs",
                                     kGnssParams,
                                     [](const Params& p, std::uint64_t seed) -> std::unique_ptr<SensorModel> {
                                         return std::make_unique<GnssReceiver>(p, seed);
                                     }};
    return info;
}
}  // namespace detail

}  // namespace hilgate::models
