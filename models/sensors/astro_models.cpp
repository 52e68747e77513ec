// Seed 3.8: the horizontal astrocompass and the astro-orientator.
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "models/errors/processes.hpp"
#include "models/sensors/astro.hpp"
#include "models/sensors/channel.hpp"
#include "models/sensors/factories.hpp"
#include "models/truth/wgs84.hpp"

namespace hilgate::models {
namespace {
using wgs84::kDeg;
constexpr double kRad2Deg = 1.0 / kDeg;

// clang-format off
constexpr std::array kCompassParams{
    ParamInfo{"star", -1.0, "catalogue index of the star (-1 = the brightest in the altitude band, re-chosen as it leaves)"},
    ParamInfo{"min_altitude_deg", 10.0, "lowest usable star altitude, deg"},
    ParamInfo{"max_altitude_deg", 70.0, "highest usable star altitude (tan h grows), deg"},
    ParamInfo{"latitude_error_sigma_deg", 0.05, "error of the latitude used to compute the star azimuth (delta phi), deg"},
    ParamInfo{"longitude_error_sigma_deg", 0.05, "error of the longitude used to compute the star azimuth (delta lambda), deg"},
    ParamInfo{"axis_tilt_sigma_deg", 0.05, "tilt of the measuring axis from the vertical (sigma of varsigma), deg"},
    ParamInfo{"sighting_noise_sigma_deg", 0.03, "fluctuation of the measured course angle of the star, deg"},
    ParamInfo{"bias_interval_s", 0.0, "redraw interval of the constant errors, s (0 = once per run)"},
};

constexpr std::array kOrientatorParams{
    ParamInfo{"min_altitude_deg", 15.0, "lowest usable star altitude, deg"},
    ParamInfo{"max_altitude_deg", 75.0, "highest usable star altitude, deg"},
    ParamInfo{"altitude_bias_sigma_deg", 0.02, "constant error of a measured altitude (stabilisation, transmission), deg"},
    ParamInfo{"altitude_noise_sigma_deg", 0.02, "fluctuation of a measured altitude (sighting), deg"},
    ParamInfo{"bias_interval_s", 0.0, "redraw interval of the constant errors, s (0 = once per run)"},
    ParamInfo{"fix_rate_hz", 1.0, "rate of two-star fixes; between fixes the last fix's error is held, Hz"},
    ParamInfo{"initial_guess_error_deg", 0.5, "error of the dead-reckoned position that starts Newton's iteration, deg"},
};
// clang-format on

struct StarView {
    int index = -1;
    astro::Horizontal hz{};
};

bool in_band(double alt, double lo, double hi) {
    return alt >= lo && alt <= hi;
}

class AstroCompass final : public SensorModel {
  public:
    AstroCompass(const Params& p, std::uint64_t seed)
        : rng_(seed),
          fixed_star_(static_cast<int>(param(p, "star"))),
          lo_(param(p, "min_altitude_deg") * kDeg),
          hi_(param(p, "max_altitude_deg") * kDeg),
          dlat_(param(p, "latitude_error_sigma_deg") * kDeg, param(p, "bias_interval_s")),
          dlon_(param(p, "longitude_error_sigma_deg") * kDeg, param(p, "bias_interval_s")),
          tilt_(param(p, "axis_tilt_sigma_deg") * kDeg, param(p, "bias_interval_s")),
          noise_(param(p, "sighting_noise_sigma_deg") * kDeg) {
        if (fixed_star_ >= static_cast<int>(astro::bright_stars().size()))
            throw std::invalid_argument("astro_compass: star index out of the catalogue (0.." +
                                        std::to_string(astro::bright_stars().size() - 1) + ")");
        outputs_ = {{"heading_deg", "deg"}};
    }
    const std::vector<OutputInfo>& outputs() const override { return outputs_; }

    void step(const TruthState& s, double dt_s) override {
        since_geometry_s_ += dt_s;
        // The star's azimuth and altitude change slowly: the error coefficients are refreshed once a second.
        if (!started_ || since_geometry_s_ >= 1.0) {
            since_geometry_s_ = 0.0;
            started_ = true;
            update_geometry(s);
        }
        const double e_lat = dlat_.step(dt_s, rng_), e_lon = dlon_.step(dt_s, rng_),
                     tilt = tilt_.step(dt_s, rng_);
        // Heading = computed azimuth - measured course angle: psi + dB + dC.
        const double delta_b = k_.per_lon * e_lon + k_.per_lat * e_lat;
        const double delta_c = tilt * tan_h_ + noise_.step(rng_);
        expected_deg_ = wgs84::wrap_360(s.heading_rad * kRad2Deg);
        output_deg_ = wgs84::wrap_360((s.heading_rad + delta_b + delta_c) * kRad2Deg);
    }
    Reference reference(std::size_t) const override {
        const double sigma = std::sqrt(sq(k_.per_lon * dlon_.sigma()) + sq(k_.per_lat * dlat_.sigma()) +
                                       sq(tan_h_ * tilt_.sigma()) + sq(noise_.sigma()));
        return {expected_deg_, sigma * kRad2Deg};
    }
    double realisation(std::size_t) const override { return output_deg_; }
    bool available(std::size_t) const override { return visible_; }

  private:
    static double sq(double x) { return x * x; }
    void update_geometry(const TruthState& s) {
        const double gmst = astro::gmst_rad(s.utc_s);
        if (fixed_star_ >= 0) star_.index = fixed_star_;
        if (star_.index >= 0) {
            const auto& st = astro::bright_stars()[static_cast<std::size_t>(star_.index)];
            star_.hz = astro::horizontal(s.lat_rad, s.lon_rad, gmst, st.ra_deg * kDeg, st.dec_deg * kDeg);
        }
        if (fixed_star_ < 0 && (star_.index < 0 || !in_band(star_.hz.altitude_rad, lo_, hi_)))
            choose(s, gmst);
        visible_ = star_.index >= 0 && in_band(star_.hz.altitude_rad, lo_, hi_);
        k_ = astro::azimuth_sensitivity(s.lat_rad, star_.hz.azimuth_rad, star_.hz.altitude_rad);
        tan_h_ = std::tan(star_.hz.altitude_rad);
    }
    void choose(const TruthState& s, double gmst) {
        star_ = {};
        const auto stars = astro::bright_stars();
        for (std::size_t i = 0; i < stars.size(); ++i) {
            const auto hz = astro::horizontal(s.lat_rad, s.lon_rad, gmst, stars[i].ra_deg * kDeg,
                                              stars[i].dec_deg * kDeg);
            if (!in_band(hz.altitude_rad, lo_ + 2 * kDeg, hi_ - 2 * kDeg))
                continue;  // margin: keep it a while
            if (star_.index < 0 ||
                stars[i].magnitude < stars[static_cast<std::size_t>(star_.index)].magnitude)
                star_ = {static_cast<int>(i), hz};
        }
    }

    Rng rng_;
    int fixed_star_;
    double lo_, hi_;
    RandomConstant dlat_, dlon_, tilt_;
    WhiteNoise noise_;
    StarView star_;
    bool visible_ = false, started_ = false;
    double since_geometry_s_ = 0.0, tan_h_ = 0.0;
    astro::AzimuthSensitivity k_{};
    double expected_deg_ = 0.0, output_deg_ = 0.0;
    std::vector<OutputInfo> outputs_;
};

class AstroOrientator final : public SensorModel {
  public:
    AstroOrientator(const Params& p, std::uint64_t seed)
        : rng_(seed),
          lo_(param(p, "min_altitude_deg") * kDeg),
          hi_(param(p, "max_altitude_deg") * kDeg),
          bias1_(param(p, "altitude_bias_sigma_deg") * kDeg, param(p, "bias_interval_s")),
          bias2_(param(p, "altitude_bias_sigma_deg") * kDeg, param(p, "bias_interval_s")),
          noise_(param(p, "altitude_noise_sigma_deg") * kDeg),
          period_s_(1.0 / param(p, "fix_rate_hz")),
          guess_error_(param(p, "initial_guess_error_deg") * kDeg) {
        outputs_ = {{"latitude_deg", "deg"}, {"longitude_deg", "deg"}};
    }
    const std::vector<OutputInfo>& outputs() const override { return outputs_; }

    void step(const TruthState& s, double dt_s) override {
        const double b1 = bias1_.step(dt_s, rng_), b2 = bias2_.step(dt_s, rng_);
        since_fix_s_ += dt_s;
        if (!started_ || since_fix_s_ >= period_s_) {
            since_fix_s_ = started_ ? std::fmod(since_fix_s_, period_s_) : 0.0;
            fix(s, b1, b2);
        }
        started_ = true;
        lat_deg_ = s.lat_rad * kRad2Deg;
        lon_deg_ = s.lon_rad * kRad2Deg;
    }
    Reference reference(std::size_t i) const override {
        return i == 0 ? Reference{lat_deg_, sigma_lat_deg_} : Reference{lon_deg_, sigma_lon_deg_};
    }
    double realisation(std::size_t i) const override {
        return i == 0 ? lat_deg_ + error_lat_deg_ : lon_deg_ + error_lon_deg_;
    }
    bool available(std::size_t) const override { return valid_; }

  private:
    void fix(const TruthState& s, double b1, double b2) {
        const double gmst = astro::gmst_rad(s.utc_s);
        const auto stars = astro::bright_stars();
        std::array<astro::Horizontal, 32> hz{};
        std::size_t best_i = 0, best_j = 0;
        double best = 0.0;
        for (std::size_t i = 0; i < stars.size(); ++i)
            hz[i] = astro::horizontal(s.lat_rad, s.lon_rad, gmst, stars[i].ra_deg * kDeg,
                                      stars[i].dec_deg * kDeg);
        for (std::size_t i = 0; i < stars.size(); ++i) {
            if (!in_band(hz[i].altitude_rad, lo_, hi_)) continue;
            for (std::size_t j = i + 1; j < stars.size(); ++j) {
                if (!in_band(hz[j].altitude_rad, lo_, hi_)) continue;
                const double q = std::abs(std::sin(hz[j].azimuth_rad - hz[i].azimuth_rad));
                if (q > best) best = q, best_i = i, best_j = j;
            }
        }
        valid_ = best > 0.05;
        if (!valid_) return;
        const auto& s1 = stars[best_i];
        const auto& s2 = stars[best_j];
        const double sh = noise_.sigma();
        const double m1 = hz[best_i].altitude_rad + b1 + noise_.step(rng_);
        const double m2 = hz[best_j].altitude_rad + b2 + noise_.step(rng_);
        const auto f =
            astro::two_star_fix(m1, s1.ra_deg * kDeg, s1.dec_deg * kDeg, m2, s2.ra_deg * kDeg,
                                s2.dec_deg * kDeg, gmst, s.lat_rad + guess_error_, s.lon_rad - guess_error_);
        valid_ = f.converged;
        error_lat_deg_ = (f.lat_rad - s.lat_rad) * kRad2Deg;
        error_lon_deg_ = wgs84::wrap_pi(f.lon_rad - s.lon_rad) * kRad2Deg;
        // Linearised covariance J^-1 diag(sigma_h^2) J^-T: it grows as A2 - A1 leaves 90 deg.
        const auto g1 = astro::altitude_gradient(s.lat_rad, hz[best_i].azimuth_rad);
        const auto g2 = astro::altitude_gradient(s.lat_rad, hz[best_j].azimuth_rad);
        const double det = g1.per_lat * g2.per_lon - g1.per_lon * g2.per_lat;
        const double var_h = bias1_.sigma() * bias1_.sigma() + sh * sh;
        sigma_lat_deg_ =
            std::sqrt(var_h * (g2.per_lon * g2.per_lon + g1.per_lon * g1.per_lon)) / std::abs(det) * kRad2Deg;
        sigma_lon_deg_ =
            std::sqrt(var_h * (g2.per_lat * g2.per_lat + g1.per_lat * g1.per_lat)) / std::abs(det) * kRad2Deg;
    }

    Rng rng_;
    double lo_, hi_;
    RandomConstant bias1_, bias2_;
    WhiteNoise noise_;
    double period_s_, guess_error_;
    double since_fix_s_ = 0.0;
    bool started_ = false, valid_ = false;
    double lat_deg_ = 0.0, lon_deg_ = 0.0, error_lat_deg_ = 0.0, error_lon_deg_ = 0.0;
    double sigma_lat_deg_ = 0.0, sigma_lon_deg_ = 0.0;
    std::vector<OutputInfo> outputs_;
};

}  // namespace

namespace detail {
const SensorTypeInfo& astro_compass_type() {
    static const SensorTypeInfo info{
        "astro_compass",
        "horizontal astrocompass (3.8): heading from a star, errors dB(dlambda, dphi) + dC = tilt*tan h",
        kCompassParams, [](const Params& p, std::uint64_t seed) -> std::unique_ptr<SensorModel> {
            return std::make_unique<AstroCompass>(p, seed);
        }};
    return info;
}
const SensorTypeInfo& astro_orientator_type() {
    static const SensorTypeInfo info{
        "astro_orientator", "astro-orientator (3.8): latitude and longitude from two star altitudes (Newton)",
        kOrientatorParams, [](const Params& p, std::uint64_t seed) -> std::unique_ptr<SensorModel> {
            return std::make_unique<AstroOrientator>(p, seed);
        }};
    return info;
}
}  // namespace detail

}  // namespace hilgate::models
