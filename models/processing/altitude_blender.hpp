#pragma once
// Integrated processing (seed 3.10/3.11): barometric + radio altimeter blending for the true altitude at low
// level. A scalar Kalman filter estimates the barometric error (random walk) from baro - (radio + terrain)
// whenever the radio altimeter is valid; the estimate is held and its uncertainty grows when it is not.
#include <optional>

namespace hilgate::models {

struct AltitudeBlenderSettings {
    double bias_random_walk_mps = 0.2;  // growth of the baro error's sigma, m per sqrt(second)
    double initial_bias_sigma_m = 50.0;
    double baro_noise_sigma_m = 3.0;
    double radio_sigma_m = 0.5;         // radio altimeter sigma at zero height
    double radio_sigma_percent = 1.5;   // plus this share of the height
    double max_radio_height_m = 500.0;  // low level: above it the radio's scale error dominates
};

struct AltitudeEstimate {
    double altitude_m = 0.0;  // true (geometric) altitude above the datum of the terrain heights
    double height_above_terrain_m = 0.0;
    double baro_error_m = 0.0;  // estimated baro reading minus true altitude
    double sigma_m = 0.0;
    bool radio_used = false;
};

class AltitudeBlender {
  public:
    explicit AltitudeBlender(AltitudeBlenderSettings settings = {});
    // baro_altitude_m: barometric altitude on the same datum as terrain_height_m (e.g. QNH altitude);
    // radio_height_m: nullopt when unavailable.
    AltitudeEstimate update(double dt_s, double baro_altitude_m, std::optional<double> radio_height_m,
                            double terrain_height_m);
    const AltitudeEstimate& estimate() const { return estimate_; }

  private:
    AltitudeBlenderSettings s_;
    double radio_fraction_;  // radio_sigma_percent / 100
    double walk_variance_rate_, baro_variance_;
    double bias_ = 0.0;
    double p_ = 0.0;
    bool initialised_ = false;
    AltitudeEstimate estimate_;
};

}  // namespace hilgate::models
