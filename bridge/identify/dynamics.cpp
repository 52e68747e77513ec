#include "bridge/identify/dynamics.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>

namespace hilgate::identify {
namespace {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

struct Fit {
    Vec theta;  // a_1..a_n, b_0..b_n, c (centred data)
    Mat cov;
    double sse = 0;
    std::size_t rows = 0;
    int n = 0, d = 0;
};

std::size_t first_row(int n, int d) {
    return static_cast<std::size_t>(n + d);
}

void fill_row(Vec& row, std::span<const double> past, std::span<const double> u, std::size_t k, int n,
              int d) {
    for (int i = 0; i < n; ++i) row[i] = past[k - 1 - i];
    for (int j = 0; j <= n; ++j) row[n + j] = u[k - d - j];
    row[2 * n + 1] = 1.0;
}

// Sum of autocorrelations of the residuals: inflates the covariance for coloured equation errors.
double colour_factor(std::span<const double> e) {
    const std::size_t lags = std::min<std::size_t>(100, e.size() / 10);
    double c0 = 0;
    for (double v : e) c0 += v * v;
    if (c0 <= 0) return 1.0;
    double sum = 0;
    for (std::size_t l = 1; l <= lags; ++l) {
        double c = 0;
        for (std::size_t k = l; k < e.size(); ++k) c += e[k] * e[k - l];
        sum += c / c0;
    }
    return std::max(1.0, 1.0 + 2.0 * sum);
}

// Least squares (instruments = nullptr) or instrumental variables with the model output as instruments.
Fit solve(std::span<const double> u, std::span<const double> y, const std::vector<double>* instruments, int n,
          int d, bool with_cov) {
    const int p = 2 * n + 2;
    Mat ztx = Mat::Zero(p, p), ztz = Mat::Zero(p, p);
    Vec zty = Vec::Zero(p), x(p), z(p);
    const std::span<const double> inst = instruments ? std::span<const double>(*instruments) : y;
    for (std::size_t k = first_row(n, d); k < y.size(); ++k) {
        fill_row(x, y, u, k, n, d);
        fill_row(z, inst, u, k, n, d);
        ztx.noalias() += z * x.transpose();
        zty += z * y[k];
        if (with_cov) ztz.noalias() += z * z.transpose();
    }
    Fit f;
    f.n = n;
    f.d = d;
    f.theta = ztx.fullPivLu().solve(zty);
    std::vector<double> e;
    e.reserve(y.size());
    for (std::size_t k = first_row(n, d); k < y.size(); ++k) {
        fill_row(x, y, u, k, n, d);
        e.push_back(y[k] - x.dot(f.theta));
        f.sse += e.back() * e.back();
    }
    f.rows = e.size();
    if (with_cov && f.rows > static_cast<std::size_t>(p)) {
        const double s2 = f.sse / static_cast<double>(f.rows - p) * colour_factor(e);
        const Mat inv = ztx.fullPivLu().inverse();
        f.cov = s2 * inv * ztz * inv.transpose();
    }
    return f;
}

std::vector<double> simulate_fit(const Fit& f, std::span<const double> u) {
    const int n = f.n;
    double asum = 0, bsum = 0;
    for (int i = 0; i < n; ++i) asum += f.theta[i];
    for (int j = 0; j <= n; ++j) bsum += f.theta[n + j];
    const double c = f.theta[2 * n + 1];
    const double start = std::abs(1 - asum) > 1e-12 ? (bsum * u[0] + c) / (1 - asum) : u[0];
    std::vector<double> x(u.size(), start);
    for (std::size_t k = first_row(n, f.d); k < u.size(); ++k) {
        double v = c;
        for (int i = 0; i < n; ++i) v += f.theta[i] * x[k - 1 - i];
        for (int j = 0; j <= n; ++j) v += f.theta[n + j] * u[k - f.d - j];
        x[k] = v;
    }
    return x;
}

// (T) or (omega, zeta) from the AR coefficients; nullopt when the poles are not those of a stable lag.
std::optional<std::vector<double>> continuous(const Vec& theta, int n, double ts) {
    if (n == 1) {
        const double a = theta[0];
        if (!(a > 0 && a < 1)) return std::nullopt;
        return std::vector<double>{-ts / std::log(a)};
    }
    const double a1 = theta[0], a2 = theta[1];
    const std::complex<double> disc = std::sqrt(std::complex<double>(a1 * a1 + 4 * a2, 0));
    const std::complex<double> z1 = (a1 + disc) / 2.0, z2 = (a1 - disc) / 2.0;
    if (std::abs(z1) >= 1 || std::abs(z2) >= 1 || std::abs(z1) == 0 || std::abs(z2) == 0) return std::nullopt;
    if (z1.imag() == 0 && (z1.real() <= 0 || z2.real() <= 0)) return std::nullopt;
    const std::complex<double> s1 = std::log(z1) / ts, s2 = std::log(z2) / ts;
    const double omega = std::sqrt(std::abs(s1 * s2));
    const double zeta = -(s1 + s2).real() / (2 * omega);
    return std::vector<double>{omega, zeta};
}

// Delta method: standard errors of the continuous parameters from the coefficients' covariance.
std::vector<double> propagate(const Fit& f, const std::vector<double>& value, double ts) {
    const int n = f.n;
    Mat jac = Mat::Zero(static_cast<int>(value.size()), f.theta.size());
    for (int i = 0; i < n; ++i) {
        Vec t = f.theta;
        const double h = 1e-7 * std::max(1e-3, std::abs(t[i]));
        t[i] += h;
        const auto moved = continuous(t, n, ts);
        if (!moved) return std::vector<double>(value.size(), 1e300);
        for (std::size_t r = 0; r < value.size(); ++r)
            jac(static_cast<int>(r), i) = ((*moved)[r] - value[r]) / h;
    }
    const Mat c = jac * f.cov * jac.transpose();
    std::vector<double> se;
    for (std::size_t r = 0; r < value.size(); ++r) se.push_back(std::sqrt(std::max(0.0, c(r, r))));
    return se;
}

Fit best_delay_fit(std::span<const double> u, std::span<const double> y, int n, double ts) {
    const int max_delay = static_cast<int>(std::min<double>(std::round(0.5 / ts), y.size() / 10.0));
    Fit best = solve(u, y, nullptr, n, 0, false);
    for (int d = 1; d <= std::min(max_delay, 50); ++d) {
        Fit f = solve(u, y, nullptr, n, d, false);
        if (f.sse / static_cast<double>(f.rows) < best.sse / static_cast<double>(best.rows))
            best = std::move(f);
    }
    return best;
}

// Instrumental-variable refinement; keeps the last stable estimate.
Fit refine(std::span<const double> u, std::span<const double> y, Fit fit, double ts) {
    for (int iter = 0; iter < 4; ++iter) {
        const auto inst = simulate_fit(fit, u);
        Fit next = solve(u, y, &inst, fit.n, fit.d, iter == 3);
        if (!continuous(next.theta, next.n, ts)) break;
        fit = std::move(next);
    }
    if (fit.cov.size() == 0) fit = solve(u, y, nullptr, fit.n, fit.d, true);
    return fit;
}

double fit_percent(std::span<const double> y, const std::vector<double>& model) {
    const double mean = std::accumulate(y.begin(), y.end(), 0.0) / static_cast<double>(y.size());
    double num = 0, den = 0;
    for (std::size_t k = 0; k < y.size(); ++k) {
        num += (y[k] - model[k]) * (y[k] - model[k]);
        den += (y[k] - mean) * (y[k] - mean);
    }
    return den > 0 ? 100.0 * (1.0 - std::sqrt(num / den)) : 0.0;
}

Dynamics fit_order(std::span<const double> u, std::span<const double> y, double ts, int n) {
    Dynamics out;
    out.order = n;
    Fit fit = refine(u, y, best_delay_fit(u, y, n, ts), ts);
    out.residual_sigma = std::sqrt(fit.sse / static_cast<double>(std::max<std::size_t>(fit.rows, 1)));
    out.fit_percent = fit_percent(y, simulate_fit(fit, u));
    out.delay_samples = fit.d;
    out.delay_s = {fit.d * ts, ts / std::sqrt(12.0), std::max(0.0, (fit.d - 1) * ts), (fit.d + 1) * ts};
    const auto value = continuous(fit.theta, n, ts);
    if (!value) {
        out.reason = std::string(kNoExcitation) + " (the fitted poles are not those of a stable link)";
        return out;
    }
    const auto se = propagate(fit, *value, ts);
    for (std::size_t r = 0; r < value->size(); ++r)
        if (!(se[r] < 0.25 * std::abs((*value)[r]))) {
            out.reason = fmt::format("{} (relative uncertainty {:.0f} %)", kNoExcitation,
                                     std::min(1e4, 100 * se[r] / std::max(std::abs((*value)[r]), 1e-300)));
            return out;
        }
    if (n == 1) out.time_constant_s = make_estimate((*value)[0], se[0]);
    if (n == 2) {
        out.omega_radps = make_estimate((*value)[0], se[0]);
        out.zeta = make_estimate((*value)[1], se[1]);
    }
    double asum = 0, bsum = 0;
    for (int i = 0; i < n; ++i) out.a.push_back(fit.theta[i]), asum += fit.theta[i];
    for (int j = 0; j <= n; ++j) bsum += fit.theta[n + j];
    for (int j = 0; j <= n; ++j) out.b.push_back(fit.theta[n + j] * (1 - asum) / bsum);
    out.identifiable = true;
    return out;
}

}  // namespace

Estimate make_estimate(double value, double std_error) {
    return {value, std_error, value - 1.96 * std_error, value + 1.96 * std_error};
}

Dynamics identify_dynamics(std::span<const double> truth, std::span<const double> y, double ts, int order) {
    const auto [lo, hi] = std::minmax_element(truth.begin(), truth.end());
    if (truth.size() < 20 || *hi - *lo <= 0) {
        Dynamics d;
        d.order = order;
        d.reason = std::string(kNoExcitation) + " (the truth is constant)";
        return d;
    }
    const double mean = std::accumulate(truth.begin(), truth.end(), 0.0) / static_cast<double>(truth.size());
    std::vector<double> uc(truth.begin(), truth.end()), yc(y.begin(), y.end());
    for (double& v : uc) v -= mean;
    for (double& v : yc) v -= mean;
    Dynamics d;
    if (order == 1 || order == 2) {
        d = fit_order(uc, yc, ts, order);
    } else {
        Dynamics first = fit_order(uc, yc, ts, 1), second = fit_order(uc, yc, ts, 2);
        const bool oscillatory = second.identifiable && second.zeta && second.zeta->value < 1;
        d = oscillatory && second.residual_sigma < 0.99 * first.residual_sigma ? std::move(second)
                                                                               : std::move(first);
    }
    if (d.identifiable) d.step = step_check(truth, y, ts, d.order);
    return d;
}

std::vector<double> simulate_link(const Dynamics& d, std::span<const double> truth) {
    std::vector<double> x(truth.begin(), truth.end());
    if (!d.identifiable || truth.empty()) return x;
    const int n = d.order;
    std::fill(x.begin(), x.end(), truth[0]);
    for (std::size_t k = first_row(n, d.delay_samples); k < truth.size(); ++k) {
        double v = 0;
        for (int i = 0; i < n; ++i) v += d.a[i] * x[k - 1 - i];
        for (int j = 0; j <= n; ++j) v += d.b[j] * truth[k - d.delay_samples - j];
        x[k] = v;
    }
    return x;
}

std::vector<double> continuous_step(int order, double t_c, double omega, double zeta, double ts,
                                    std::size_t n) {
    std::vector<double> y(n);
    for (std::size_t k = 0; k < n; ++k) {
        const double t = static_cast<double>(k) * ts;
        if (order == 1) {
            y[k] = t_c > 0 ? 1 - std::exp(-t / t_c) : 1;
        } else if (zeta < 1) {
            const double wd = omega * std::sqrt(1 - zeta * zeta);
            y[k] = 1 - std::exp(-zeta * omega * t) *
                           (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
        } else if (zeta == 1) {
            y[k] = 1 - std::exp(-omega * t) * (1 + omega * t);
        } else {
            const double r = std::sqrt(zeta * zeta - 1), s1 = -omega * (zeta - r), s2 = -omega * (zeta + r);
            y[k] = 1 + (s2 * std::exp(s1 * t) - s1 * std::exp(s2 * t)) / (s1 - s2);
        }
    }
    return y;
}

}  // namespace hilgate::identify
