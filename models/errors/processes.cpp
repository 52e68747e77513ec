#include "models/errors/processes.hpp"

namespace hilgate::models {

void RandomConstant::redraw(Rng& rng) {
    value_ = rng.normal(sigma_);
    pending_ = false;
    if (interval_s_ > 0.0 && age_s_ >= interval_s_) age_s_ = std::fmod(age_s_, interval_s_);
}

void GaussMarkov::discretise(double dt_s) {
    cached_dt_ = dt_s;
    phi_ = std::exp(-dt_s / tau_s_);
    q_ = sigma_ * std::sqrt(1.0 - phi_ * phi_);
}

}  // namespace hilgate::models
