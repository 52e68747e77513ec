#include "models/errors/links.hpp"

namespace hilgate::models {

void SecondOrderLink::set_dynamics(double omega_radps, double zeta) {
    if (omega_radps == omega_ && zeta == zeta_) return;
    omega_ = omega_radps;
    zeta_ = zeta;
    cached_dt_ = -1.0;
}

// exp(A*dt) for A = [[0, 1], [-w^2, -2 z w]] through the closed form for 2x2 matrices:
// exp(A t) = e^{m t} ((c - m s) I + s A), m = trace/2, c/s = cosh/sinh (or cos/sin) of d*t divided by d.
void SecondOrderLink::update(double dt_s) {
    if (dt_s == cached_dt_) return;
    cached_dt_ = dt_s;
    const double w = omega_;
    const double m = -zeta_ * w;
    const double disc = m * m - w * w;  // (trace/2)^2 - det
    double c = 1.0;
    double s = dt_s;  // sinh(d t)/d, limit d -> 0
    if (disc > 1e-12 * w * w) {
        const double d = std::sqrt(disc);
        c = std::cosh(d * dt_s);
        s = std::sinh(d * dt_s) / d;
    } else if (disc < -1e-12 * w * w) {
        const double d = std::sqrt(-disc);
        c = std::cos(d * dt_s);
        s = std::sin(d * dt_s) / d;
    }
    const double e = std::exp(m * dt_s);
    const double a00 = 0.0, a01 = 1.0, a10 = -w * w, a11 = 2.0 * m;
    phi_[0] = e * ((c - m * s) + s * a00);
    phi_[1] = e * (s * a01);
    phi_[2] = e * (s * a10);
    phi_[3] = e * ((c - m * s) + s * a11);
    // Gamma = A^{-1} (Phi - I) B with B = (0, w^2); A^{-1} = [[-2zw, -1], [w^2, 0]] / w^2.
    const double b1 = w * w;
    const double r0 = phi_[1] * b1;          // ((Phi - I) B)_0
    const double r1 = (phi_[3] - 1.0) * b1;  // ((Phi - I) B)_1
    gamma_[0] = (2.0 * m * r0 - r1) / (w * w);
    gamma_[1] = r0;
}

void SecondOrderLink::discrete(double dt_s, double phi[4], double gamma[2]) {
    update(dt_s);
    for (int i = 0; i < 4; ++i) phi[i] = phi_[i];
    gamma[0] = gamma_[0];
    gamma[1] = gamma_[1];
}

double second_order_noise_gain(SecondOrderLink& link, double dt_s) {
    double f[4];
    double g[2];
    link.discrete(dt_s, f, g);
    // P = F P F' + g g' for symmetric P = [[p, q], [q, r]]: iterate to convergence (the link is stable).
    double p = 0.0, q = 0.0, r = 0.0;
    for (int i = 0; i < 100000; ++i) {
        const double np = f[0] * f[0] * p + 2 * f[0] * f[1] * q + f[1] * f[1] * r + g[0] * g[0];
        const double nq = f[0] * f[2] * p + (f[0] * f[3] + f[1] * f[2]) * q + f[1] * f[3] * r + g[0] * g[1];
        const double nr = f[2] * f[2] * p + 2 * f[2] * f[3] * q + f[3] * f[3] * r + g[1] * g[1];
        const bool done = std::abs(np - p) <= 1e-14 * np;
        p = np;
        q = nq;
        r = nr;
        if (done) break;
    }
    return p;
}

}  // namespace hilgate::models
