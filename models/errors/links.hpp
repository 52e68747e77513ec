#pragma once
// Dynamic links of the seed's channels, discretised exactly with a zero-order hold on the input, so a step
// response matches the continuous link at any step size.
#include <cmath>

namespace hilgate::models {

// T*y' + y = u. T <= 0 is a pass-through.
class FirstOrderLag {
  public:
    FirstOrderLag() = default;
    explicit FirstOrderLag(double time_constant_s) : t_(time_constant_s) {}
    void set_time_constant(double time_constant_s) {
        if (time_constant_s != t_) {
            t_ = time_constant_s;
            cached_dt_ = -1.0;
        }
    }
    double time_constant_s() const { return t_; }
    void reset(double y) {
        y_ = y;
        primed_ = true;
    }
    bool primed() const { return primed_; }
    double output() const { return y_; }
    // The pole a = exp(-dt/T) of the discrete link (0 for a pass-through).
    double pole(double dt_s) {
        update(dt_s);
        return a_;
    }
    double step(double u, double dt_s) {
        if (!primed_) reset(u);
        update(dt_s);
        y_ = a_ * y_ + one_minus_a_ * u;
        return y_;
    }

  private:
    void update(double dt_s) {
        if (dt_s == cached_dt_) return;
        cached_dt_ = dt_s;
        a_ = t_ > 0.0 ? std::exp(-dt_s / t_) : 0.0;
        one_minus_a_ = 1.0 - a_;
    }
    double t_ = 0.0;
    double y_ = 0.0;
    double a_ = 0.0;
    double one_minus_a_ = 1.0;
    double cached_dt_ = -1.0;
    bool primed_ = false;
};

// y'' + 2*zeta*omega*y' + omega^2*y = omega^2*u, state (y, y').
class SecondOrderLink {
  public:
    SecondOrderLink() = default;
    SecondOrderLink(double omega_radps, double zeta) : omega_(omega_radps), zeta_(zeta) {}
    // Changes omega/zeta (air data channels whose dynamics vary with altitude and speed).
    void set_dynamics(double omega_radps, double zeta);
    double omega_radps() const { return omega_; }
    double zeta() const { return zeta_; }
    void reset(double y) {
        y_ = y;
        v_ = 0.0;
        primed_ = true;
    }
    bool primed() const { return primed_; }
    double output() const { return y_; }
    double rate() const { return v_; }
    double step(double u, double dt_s) {
        if (!primed_) reset(u);
        if (dt_s != cached_dt_) update(dt_s);
        const double y = phi_[0] * y_ + phi_[1] * v_ + gamma_[0] * u;
        const double v = phi_[2] * y_ + phi_[3] * v_ + gamma_[1] * u;
        y_ = y;
        v_ = v;
        return y_;
    }
    // Discrete transition (row major 2x2) and input vector for dt_s; used for stationary variances.
    void discrete(double dt_s, double phi[4], double gamma[2]);

  private:
    void update(double dt_s);
    double omega_ = 1.0;
    double zeta_ = 1.0;
    double y_ = 0.0;
    double v_ = 0.0;
    double phi_[4]{};
    double gamma_[2]{};
    double cached_dt_ = -1.0;
    bool primed_ = false;
};

// Stationary variance gain of a first-order lag driven by unit-variance white noise held over each step:
// var(y) = (1 - a) / (1 + a).
inline double lag_noise_gain(double pole) {
    return (1.0 - pole) / (1.0 + pole);
}
// Same for the second-order link (solves the discrete Lyapunov equation for the output variance).
double second_order_noise_gain(SecondOrderLink& link, double dt_s);

}  // namespace hilgate::models
