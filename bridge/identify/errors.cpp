#include "bridge/identify/errors.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace hilgate::identify {
namespace {

double mean_of(std::span<const double> v) {
    return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// 1.4826 * median absolute deviation: a sigma that ignores the transients of a slightly wrong link.
double robust_sigma(std::vector<double> v) {
    if (v.empty()) return 0;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    const double med = *mid;
    for (double& x : v) x = std::abs(x - med);
    std::nth_element(v.begin(), mid, v.end());
    return 1.4826 * *mid;
}

// Centred moving average over an odd window (shrinking at the ends).
std::vector<double> moving_average(std::span<const double> v, std::size_t window) {
    std::vector<double> prefix(v.size() + 1, 0.0), out(v.size());
    for (std::size_t k = 0; k < v.size(); ++k) prefix[k + 1] = prefix[k] + v[k];
    const std::size_t half = window / 2;
    for (std::size_t k = 0; k < v.size(); ++k) {
        const std::size_t lo = k > half ? k - half : 0, hi = std::min(v.size(), k + half + 1);
        out[k] = (prefix[hi] - prefix[lo]) / static_cast<double>(hi - lo);
    }
    return out;
}

// Integrated autocorrelation of the fast part (how many samples one independent sample is worth).
double correlation_samples(std::span<const double> v) {
    double c0 = 0;
    for (double x : v) c0 += x * x;
    if (c0 <= 0) return 1;
    double sum = 0;
    for (std::size_t l = 1; l <= std::min<std::size_t>(50, v.size() / 4); ++l) {
        double c = 0;
        for (std::size_t k = l; k < v.size(); ++k) c += v[k] * v[k - l];
        if (c <= 0) break;
        sum += c / c0;
    }
    return 1 + 2 * sum;
}

void fit_bias_scale(std::span<const double> u, std::span<const double> r, ErrorModel& m) {
    const double mu = mean_of(u);
    double suu = 0;
    for (double v : u) suu += (v - mu) * (v - mu);
    m.mean_error = mean_of(r);
    const double span = *std::max_element(u.begin(), u.end()) - *std::min_element(u.begin(), u.end());
    double slope = 0;
    if (suu > 0 && span > 1e-9 * std::max(1.0, std::abs(mu))) {
        double sur = 0;
        for (std::size_t k = 0; k < u.size(); ++k) sur += (u[k] - mu) * (r[k] - m.mean_error);
        slope = sur / suu;
        m.scale_factor = Estimate{slope, 0, 0, 0};
    }
    m.bias.value = m.mean_error - slope * mu;
}

// Standard errors of the mean error and the slope, from the variance of the mean the noise terms allow.
void bias_errors(std::span<const double> u, double var_mean, ErrorModel& m) {
    const double n = static_cast<double>(u.size());
    const double mu = mean_of(u);
    double suu = 0;
    for (double v : u) suu += (v - mu) * (v - mu);
    const double se_mean = std::sqrt(var_mean);
    if (m.scale_factor) {
        const double se_slope = se_mean * std::sqrt(n / suu);
        m.scale_factor = make_estimate(m.scale_factor->value, se_slope);
        m.bias = make_estimate(m.bias.value, std::sqrt(var_mean + mu * mu * se_slope * se_slope));
    } else {
        m.bias = make_estimate(m.bias.value, se_mean);
    }
}

std::vector<double> block_means(std::span<const double> v, std::size_t block) {
    std::vector<double> out;
    for (std::size_t k = 0; k + block <= v.size(); k += block)
        out.push_back(std::accumulate(v.begin() + static_cast<std::ptrdiff_t>(k),
                                      v.begin() + static_cast<std::ptrdiff_t>(k + block), 0.0) /
                      static_cast<double>(block));
    return out;
}

// First-order Gauss-Markov from the block means: AR(1) with Kendall's bias correction, the variance
// corrected for the mean removed, the averaging within a block and the fast noise left in it.
void fit_gauss_markov(std::span<const double> slow_in, double dt_b, double fast_var_in_block, double record_s,
                      ErrorModel& m) {
    std::vector<double> s(slow_in.begin(), slow_in.end());
    const double mu = mean_of(s);
    for (double& v : s) v -= mu;
    const double count = static_cast<double>(s.size());
    double c0 = 0, c1 = 0;
    for (std::size_t j = 0; j < s.size(); ++j) c0 += s[j] * s[j], c1 += j ? s[j] * s[j - 1] : 0.0;
    if (s.size() < 20 || c0 <= 0) return;
    const std::size_t lags = std::min<std::size_t>(s.size() / 4, 200);
    for (std::size_t l = 0; l <= lags; ++l) {
        double c = 0;
        for (std::size_t j = l; j < s.size(); ++j) c += s[j] * s[j - l];
        m.acf_lag_s.push_back(static_cast<double>(l) * dt_b);
        m.acf.push_back(c / c0);
    }
    const double var_s = c0 / count;
    const double signal = var_s - fast_var_in_block;
    const double raw = c1 / c0 * var_s / std::max(signal, 1e-300);
    if (!(signal > 0.1 * var_s) || !(raw > 0.05)) return;
    // Block means of an AR(1) have lag-1 correlation phi / g(x), g the averaging loss: solve for phi.
    auto averaging = [](double x) { return x < 1e-6 ? 1.0 : 2 / (x * x) * (x - 1 + std::exp(-x)); };
    double phi = raw, tau = 0;
    for (int i = 0; i < 30; ++i) {
        phi = std::min(raw * (tau > 0 ? averaging(dt_b / tau) : 1.0), 0.9999);
        phi = std::min(phi + (1 + 3 * phi) / count, 0.9999);
        tau = -dt_b / std::log(phi);
    }
    const double x = dt_b / tau;
    const double mean_loss = std::clamp(1 - (1 + phi) / ((1 - phi) * count), 0.5, 1.0);
    const double sigma = std::sqrt(signal / (averaging(x) * mean_loss));
    m.gm_tau_s = make_estimate(tau, tau * std::sqrt(2 * tau / record_s));
    m.gm_sigma = make_estimate(sigma, sigma * std::sqrt(tau / record_s));
    if (tau > record_s / 5)
        m.warnings.push_back(
            fmt::format("the slow error's correlation time ({:.3g} s) is over a fifth of the "
                        "record: it reads as bias or random walk",
                        tau));
}

// sigma of the fast part in bins of equal count over the truth, and a polynomial through them.
std::optional<SigmaFit> sigma_bins(std::span<const double> u, std::span<const double> fast, int degree,
                                   double x_scale) {
    std::vector<std::size_t> order(u.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return u[a] < u[b]; });
    const std::size_t bins = 8, per = order.size() / bins;
    if (per < 100) return std::nullopt;
    SigmaFit f;
    for (std::size_t b = 0; b < bins; ++b) {
        std::vector<double> v;
        double centre = 0;
        for (std::size_t i = b * per; i < (b + 1) * per; ++i)
            v.push_back(fast[order[i]]), centre += u[order[i]];
        f.centre.push_back(centre / static_cast<double>(per) * x_scale);
        f.sigma.push_back(robust_sigma(std::move(v)));
        f.count.push_back(static_cast<long long>(per));
    }
    const double width = f.centre.back() - f.centre.front();
    if (!(width > 0)) return std::nullopt;
    Eigen::MatrixXd a(bins, degree + 1);
    Eigen::VectorXd y(bins);
    for (std::size_t b = 0; b < bins; ++b) {
        for (int p = 0; p <= degree; ++p) a(b, p) = std::pow(f.centre[b], p);
        y[b] = f.sigma[b];
    }
    const Eigen::VectorXd c = a.colPivHouseholderQr().solve(y);
    const double dof = static_cast<double>(bins) - degree - 1;
    const double s2 = (y - a * c).squaredNorm() / std::max(dof, 1.0);
    const Eigen::MatrixXd cov = s2 * (a.transpose() * a).inverse();
    for (int p = 0; p <= degree; ++p)
        f.coeff.push_back(make_estimate(c[p], std::sqrt(std::max(0.0, cov(p, p)))));
    return f;
}

}  // namespace

ErrorModel identify_errors(std::span<const double> truth, std::span<const double> y,
                           std::span<const double> model, double ts, const ErrorOptions& o) {
    ErrorModel m;
    const std::size_t n = y.size();
    std::vector<double> r(n);
    for (std::size_t k = 0; k < n; ++k) r[k] = y[k] - model[k];
    fit_bias_scale(truth, r, m);
    const double slope = m.scale_factor ? m.scale_factor->value : 0.0;
    for (std::size_t k = 0; k < n; ++k) r[k] -= m.bias.value + slope * truth[k];
    const auto window = static_cast<std::size_t>(
        std::clamp<double>(2 * std::round(5 * o.settle_s / ts) + 1, 11, std::max<double>(11, n / 20.0)));
    const auto smooth = moving_average(r, window);
    std::vector<double> fast(n);
    for (std::size_t k = 0; k < n; ++k) fast[k] = r[k] - smooth[k];
    const double kappa = correlation_samples(fast);
    const double white =
        robust_sigma(fast) / std::sqrt(std::max(0.5, 1 - kappa / static_cast<double>(window)));
    const double n_eff = static_cast<double>(n) / kappa;
    m.white_sigma = make_estimate(white, white / std::sqrt(2 * n_eff));
    const double record_s = static_cast<double>(n) * ts;
    const auto slow = block_means(r, window);
    fit_gauss_markov(slow, static_cast<double>(window) * ts,
                     white * white * kappa / static_cast<double>(window), record_s, m);
    double var_mean = white * white / n_eff;
    if (m.gm_sigma) {
        // The slow error leaks sigma^2 x / 6 into the fast part (x = window / tau): take it out.
        const double leak = m.gm_sigma->value * m.gm_sigma->value * static_cast<double>(window) * ts /
                            (6 * m.gm_tau_s->value);
        const double w = std::sqrt(std::max(0.0, white * white - leak));
        m.white_sigma = make_estimate(w, w / std::sqrt(2 * n_eff));
        const double phi = std::exp(-ts / m.gm_tau_s->value);
        var_mean += m.gm_sigma->value * m.gm_sigma->value * (1 + phi) / ((1 - phi) * static_cast<double>(n));
    }
    bias_errors(truth, var_mean, m);
    if (o.sigma_degree > 0) m.sigma_vs_truth = sigma_bins(truth, fast, o.sigma_degree, o.x_scale);
    m.residual = std::move(r);
    return m;
}

}  // namespace hilgate::identify
