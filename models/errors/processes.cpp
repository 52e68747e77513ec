#include "models/errors/processes.hpp"

namespace hilgate::models {

double RandomConstant::step(double dt_s, Rng& rng) {
    if (sigma_ <= 0.0) return 0.0;
    age_s_ += dt_s;
    if (!drawn_ || (interval_s_ > 0.0 && age_s_ >= interval_s_)) {
        value_ = sigma_ > 0.0 ? rng.normal(sigma_) : 0.0;
        drawn_ = true;
        if (interval_s_ > 0.0 && age_s_ >= interval_s_) age_s_ = std::fmod(age_s_, interval_s_);
    }
    return value_;
}

double GaussMarkov::step(double dt_s, Rng& rng) {
    if (sigma_ <= 0.0) return 0.0;
    if (!started_) {
        value_ = rng.normal(sigma_);
        started_ = true;
    }
    if (dt_s != cached_dt_) {
        cached_dt_ = dt_s;
        phi_ = std::exp(-dt_s / tau_s_);
        q_ = sigma_ * std::sqrt(1.0 - phi_ * phi_);
    }
    value_ = phi_ * value_ + q_ * rng.normal();
    return value_;
}

}  // namespace hilgate::models
