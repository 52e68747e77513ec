#include "models/processing/altitude_blender.hpp"

#include <cmath>

namespace hilgate::models {

AltitudeBlender::AltitudeBlender(AltitudeBlenderSettings settings)
    : s_(settings),
      radio_fraction_(settings.radio_sigma_percent / 100.0),
      walk_variance_rate_(settings.bias_random_walk_mps * settings.bias_random_walk_mps),
      baro_variance_(settings.baro_noise_sigma_m * settings.baro_noise_sigma_m),
      p_(settings.initial_bias_sigma_m * settings.initial_bias_sigma_m) {}

AltitudeEstimate AltitudeBlender::update(double dt_s, double baro, std::optional<double> radio,
                                         double terrain) {
    p_ += walk_variance_rate_ * dt_s;
    const bool use = radio && *radio >= 0.0 && *radio <= s_.max_radio_height_m;
    const double radio_sigma = use ? s_.radio_sigma_m + radio_fraction_ * *radio : 0.0;
    if (use) {
        const double r = radio_sigma * radio_sigma + baro_variance_;
        const double z = baro - (*radio + terrain);
        if (!initialised_) {
            bias_ = z;
            p_ = r;
            initialised_ = true;
        } else {
            const double k = p_ / (p_ + r);
            bias_ += k * (z - bias_);
            p_ *= 1.0 - k;
        }
    }
    estimate_.radio_used = use;
    estimate_.baro_error_m = bias_;
    estimate_.altitude_m = baro - bias_;
    estimate_.height_above_terrain_m = estimate_.altitude_m - terrain;
    estimate_.sigma_m = std::sqrt(p_ + baro_variance_);
    if (use) {
        // At low level the radio height itself is the better height: blend both by their variances; the
        // blend's variance 1 / (1/var + 1/radio_var) is w * radio_var.
        const double var = estimate_.sigma_m * estimate_.sigma_m;
        const double radio_var = radio_sigma * radio_sigma;
        const double w = var / (var + radio_var);
        estimate_.height_above_terrain_m = (1.0 - w) * estimate_.height_above_terrain_m + w * *radio;
        estimate_.altitude_m = estimate_.height_above_terrain_m + terrain;
        estimate_.sigma_m = std::sqrt(w * radio_var);
    }
    return estimate_;
}

}  // namespace hilgate::models
