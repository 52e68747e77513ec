#include "models/processing/altitude_blender.hpp"

#include <cmath>

namespace hilgate::models {

AltitudeBlender::AltitudeBlender(AltitudeBlenderSettings settings)
    : s_(settings), p_(settings.initial_bias_sigma_m * settings.initial_bias_sigma_m) {}

AltitudeEstimate AltitudeBlender::update(double dt_s, double baro, std::optional<double> radio,
                                         double terrain) {
    p_ += s_.bias_random_walk_mps * s_.bias_random_walk_mps * dt_s;
    const bool use = radio && *radio >= 0.0 && *radio <= s_.max_radio_height_m;
    if (use) {
        const double sr = s_.radio_sigma_m + s_.radio_sigma_percent / 100.0 * *radio;
        const double r = sr * sr + s_.baro_noise_sigma_m * s_.baro_noise_sigma_m;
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
    estimate_.sigma_m = std::sqrt(p_ + s_.baro_noise_sigma_m * s_.baro_noise_sigma_m);
    if (use) {
        // At low level the radio height itself is the better height: blend both by their variances.
        const double sr = s_.radio_sigma_m + s_.radio_sigma_percent / 100.0 * *radio;
        const double w =
            estimate_.sigma_m * estimate_.sigma_m / (estimate_.sigma_m * estimate_.sigma_m + sr * sr);
        estimate_.height_above_terrain_m = (1.0 - w) * estimate_.height_above_terrain_m + w * *radio;
        estimate_.altitude_m = estimate_.height_above_terrain_m + terrain;
        estimate_.sigma_m =
            std::sqrt(1.0 / (1.0 / (estimate_.sigma_m * estimate_.sigma_m) + 1.0 / (sr * sr)));
    }
    return estimate_;
}

}  // namespace hilgate::models
