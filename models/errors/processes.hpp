#pragma once
// Error processes of the seed's sensor models. Each one is stepped with the step size dt_s and returns its
// current value; all are exact discretisations of their continuous definitions.
#include <cmath>
#include <limits>

#include "models/errors/rng.hpp"

namespace hilgate::models {

// A random constant: drawn once per run (interval_s <= 0) or redrawn every estimation interval.
class RandomConstant {
  public:
    RandomConstant() = default;
    RandomConstant(double sigma, double interval_s)
        : sigma_(sigma),
          interval_s_(interval_s),
          due_s_(sigma > 0.0 && interval_s > 0.0 ? interval_s : kNever),
          pending_(sigma > 0.0) {}
    double sigma() const { return sigma_; }
    double value() const { return value_; }
    // Draws when sigma > 0 and (not drawn yet, or interval_s > 0 and the age reached it), in one rarely
    // taken branch (whether a sigma is zero differs from channel to channel and would mispredict).
    double step(double dt_s, Rng& rng) {
        age_s_ += dt_s;
        if ((age_s_ >= due_s_) | pending_) redraw(rng);
        return value_;
    }

  private:
    static constexpr double kNever = std::numeric_limits<double>::quiet_NaN();  // no age is >= NaN
    void redraw(Rng& rng);
    double sigma_ = 0.0;
    double interval_s_ = 0.0;
    double age_s_ = 0.0;
    double value_ = 0.0;
    double due_s_ = kNever;  // the age of the next redraw
    bool pending_ = false;   // sigma > 0 and not drawn yet
};

// White noise of a given standard deviation per sample.
class WhiteNoise {
  public:
    WhiteNoise() = default;
    explicit WhiteNoise(double sigma) : sigma_(sigma) {}
    double sigma() const { return sigma_; }
    double step(Rng& rng) { return sigma_ > 0.0 ? rng.normal(sigma_) : 0.0; }

  private:
    double sigma_ = 0.0;
};

// First-order Gauss-Markov: x' = -x/tau + w, stationary standard deviation sigma; starts stationary.
class GaussMarkov {
  public:
    GaussMarkov() = default;
    GaussMarkov(double sigma, double tau_s) : sigma_(sigma), tau_s_(tau_s) {}
    double sigma() const { return sigma_; }
    double tau_s() const { return tau_s_; }
    double value() const { return value_; }
    double step(double dt_s, Rng& rng) {
        if (sigma_ <= 0.0) return 0.0;
        if (!started_) {
            value_ = rng.normal(sigma_);
            started_ = true;
        }
        if (dt_s != cached_dt_) discretise(dt_s);
        value_ = phi_ * value_ + q_ * rng.normal();
        return value_;
    }

  private:
    void discretise(double dt_s);
    double sigma_ = 0.0;
    double tau_s_ = 1.0;
    double value_ = 0.0;
    double cached_dt_ = -1.0;
    double phi_ = 0.0;
    double q_ = 0.0;
    bool started_ = false;
};

// Random walk: x' = w, with sigma_per_sqrt_s the standard deviation growth per square-root second.
class RandomWalk {
  public:
    RandomWalk() = default;
    explicit RandomWalk(double sigma_per_sqrt_s) : q_(sigma_per_sqrt_s) {}
    double value() const { return value_; }
    double sigma_at(double t_s) const { return q_ * std::sqrt(t_s); }
    double step(double dt_s, Rng& rng) {
        if (q_ > 0.0) value_ += q_ * std::sqrt(dt_s) * rng.normal();
        return value_;
    }

  private:
    double q_ = 0.0;
    double value_ = 0.0;
};

// Standard deviation of the integral over t_s of a stationary Gauss-Markov process (sigma, tau).
inline double integrated_markov_sigma(double sigma, double tau_s, double t_s) {
    if (sigma <= 0.0 || tau_s <= 0.0) return 0.0;
    const double x = t_s / tau_s;
    return sigma * tau_s * std::sqrt(2.0 * (x - 1.0 + std::exp(-x)));
}

}  // namespace hilgate::models
