#include "bridge/identify/allan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace hilgate::identify {
namespace {

// Regularised lower incomplete gamma P(a, x): series below a + 1, Lentz's continued fraction above.
double gamma_p(double a, double x) {
    if (x <= 0) return 0;
    const double log_front = a * std::log(x) - x - std::lgamma(a);
    if (x < a + 1) {
        double term = 1.0 / a, sum = term;
        for (int n = 1; n < 500 && std::abs(term) > 1e-16 * std::abs(sum); ++n) {
            term *= x / (a + n);
            sum += term;
        }
        return std::clamp(sum * std::exp(log_front), 0.0, 1.0);
    }
    const double tiny = 1e-300;
    double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
    for (int i = 1; i < 500; ++i) {
        const double an = -i * (i - a);
        b += 2;
        d = an * d + b;
        d = std::abs(d) < tiny ? tiny : d;
        c = b + an / c;
        c = std::abs(c) < tiny ? tiny : c;
        d = 1 / d;
        const double delta = d * c;
        h *= delta;
        if (std::abs(delta - 1) < 1e-16) break;
    }
    return std::clamp(1.0 - std::exp(log_front) * h, 0.0, 1.0);
}

struct LineFit {
    double log_c = 0;  // log10 sigma at tau = 1 s
    double from = 0, to = 0;
};

// Weighted mean of log sigma - slope log tau over the points near the slope: the intercept of a fixed-slope
// line.
std::optional<LineFit> fit_fixed_slope(std::span<const AllanPoint> pts, std::span<const double> local,
                                       double slope) {
    double sw = 0, swc = 0;
    LineFit fit{0, std::numeric_limits<double>::max(), 0};
    for (std::size_t i = 0; i < pts.size(); ++i) {
        if (std::abs(local[i] - slope) > 0.2 || pts[i].adev <= 0) continue;
        const double w = std::max(pts[i].clusters - 1, 1.0);
        sw += w;
        swc += w * (std::log10(pts[i].adev) - slope * std::log10(pts[i].tau_s));
        fit.from = std::min(fit.from, pts[i].tau_s);
        fit.to = std::max(fit.to, pts[i].tau_s);
    }
    if (sw == 0) return std::nullopt;
    fit.log_c = swc / sw;
    return fit;
}

// Slope at each point from its neighbours in log-log (one-sided at the ends).
std::vector<double> local_slopes(std::span<const AllanPoint> pts) {
    std::vector<double> s(pts.size(), 0.0);
    auto slope = [&](std::size_t a, std::size_t b) {
        if (pts[a].adev <= 0 || pts[b].adev <= 0) return 0.0;
        return std::log(pts[b].adev / pts[a].adev) / std::log(pts[b].tau_s / pts[a].tau_s);
    };
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const std::size_t a = i == 0 ? 0 : i - 1;
        const std::size_t b = i + 1 < pts.size() ? i + 1 : i;
        s[i] = a == b ? 0.0 : slope(a, b);
    }
    return s;
}

// Neumaier's compensated sum: the rounding error of each add is carried, so the sum of millions of terms is
// as good as if it were kept exactly and rounded once.
struct CompensatedSum {
    double sum = 0, carry = 0;
    void add(double v) {
        const double t = sum + v;
        carry += std::abs(sum) >= std::abs(v) ? (sum - t) + v : (v - t) + sum;
        sum = t;
    }
    double value() const { return sum + carry; }
};

// Partial sums of (x[k+2m] - 2 x[k+m] + x[k])^2 in two-lane vectors (GCC / clang vector extensions, SSE2 on
// x86-64): one running sum is a chain of dependent adds that its latency bounds; four lanes overlap.
struct Partial {
    using V2 = double __attribute__((vector_size(16)));
    V2 lo = {0, 0}, hi = {0, 0};
    double tail = 0;
    static V2 load(const double* p) {
        V2 v;
        std::memcpy(&v, p, sizeof v);
        return v;
    }
    void add(const double* a, std::size_t m, std::size_t from, std::size_t to) {
        const V2 two = {2, 2};
        std::size_t k = from;
        for (; k + 4 <= to; k += 4) {
            const V2 d0 = load(a + k + 2 * m) - two * load(a + k + m) + load(a + k);
            const V2 d1 = load(a + k + 2 + 2 * m) - two * load(a + k + 2 + m) + load(a + k + 2);
            lo += d0 * d0;
            hi += d1 * d1;
        }
        for (; k < to; ++k) {
            const double d = a[k + 2 * m] - 2 * a[k + m] + a[k];
            tail += d * d;
        }
    }
    double total() const { return ((lo[0] + lo[1]) + (hi[0] + hi[1])) + tail; }
};

AllanTerm term_at(const LineFit& f, double slope, double read_tau, double factor) {
    const double adev = std::pow(10.0, f.log_c + slope * std::log10(read_tau));
    return {adev * factor, read_tau, adev, f.from, f.to};
}

}  // namespace

double chi_squared_quantile(double p, double nu) {
    double lo = 0, hi = std::max(10.0, 10 * nu);
    while (gamma_p(nu / 2, hi / 2) < p) hi *= 2;
    for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
        const double mid = 0.5 * (lo + hi);
        (gamma_p(nu / 2, mid / 2) < p ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

std::vector<AllanPoint> overlapping_adev(std::span<const double> y, double tau0_s) {
    const std::size_t count = y.size();
    std::vector<AllanPoint> out;
    if (count < 2 || !(tau0_s > 0)) return out;
    // The mean in four partial sums: its rounding only tilts the phase by a straight line, which every second
    // difference takes out again.
    double part[4] = {0, 0, 0, 0};
    std::size_t k0 = 0;
    for (; k0 + 4 <= count; k0 += 4)
        for (std::size_t j = 0; j < 4; ++j) part[j] += y[k0 + j];
    for (; k0 < count; ++k0) part[0] += y[k0];
    const double mean = ((part[0] + part[1]) + (part[2] + part[3])) / static_cast<double>(count);
    // Phase of the mean-removed series, summed with compensation so short-tau differences do not cancel (as
    // exact as long double here, and several times faster than x87 arithmetic).
    std::vector<double> x(count + 1);
    CompensatedSum phase;
    x[0] = 0;
    for (std::size_t k = 0; k < count; ++k) {
        phase.add((y[k] - mean) * tau0_s);
        x[k + 1] = phase.value();
    }
    const std::size_t phases = count + 1;
    std::vector<std::size_t> ms;
    for (std::size_t m = 1; 2 * m <= count; m *= 2) ms.push_back(m);
    // Sum of squared second differences at each m. Short m run together block by block, so each block of x
    // is read from memory once for all of them (it stays in cache while they use it); long m take a pass each.
    std::vector<Partial> sums(ms.size());
    constexpr std::size_t kBlock = 8192, kShortM = 65536;
    for (std::size_t b = 0; b < phases; b += kBlock)
        for (std::size_t i = 0; i < ms.size() && ms[i] <= kShortM; ++i)
            sums[i].add(x.data(), ms[i], b, std::min(b + kBlock, phases - 2 * ms[i]));
    for (std::size_t i = 0; i < ms.size(); ++i)
        if (ms[i] > kShortM) sums[i].add(x.data(), ms[i], 0, phases - 2 * ms[i]);
    for (std::size_t i = 0; i < ms.size(); ++i) {
        const std::size_t m = ms[i], terms = phases - 2 * m;
        const double tau = static_cast<double>(m) * tau0_s;
        const double adev = std::sqrt(sums[i].total() / (2 * tau * tau * static_cast<double>(terms)));
        const double clusters = static_cast<double>(count) / static_cast<double>(m);
        const double edf = std::max(clusters - 1, 1.0);
        out.push_back({tau, adev, adev * std::sqrt(edf / chi_squared_quantile(0.975, edf)),
                       adev * std::sqrt(edf / chi_squared_quantile(0.025, edf)),
                       static_cast<long long>(terms), clusters});
    }
    return out;
}

AllanTerms read_noise_terms(std::span<const AllanPoint> pts, double record_s) {
    AllanTerms t;
    if (pts.size() < 2) {
        t.warnings.push_back("too few samples for an Allan deviation");
        return t;
    }
    const auto local = local_slopes(pts);
    if (auto f = fit_fixed_slope(pts, local, -1.0))
        t.quantisation = term_at(*f, -1.0, std::sqrt(3.0), 1 / std::sqrt(3.0));
    if (auto f = fit_fixed_slope(pts, local, -0.5)) t.white = term_at(*f, -0.5, 1.0, 1.0);
    if (auto f = fit_fixed_slope(pts, local, 0.5)) t.random_walk = term_at(*f, 0.5, 3.0, 1.0);
    if (auto f = fit_fixed_slope(pts, local, 1.0)) t.rate_ramp = term_at(*f, 1.0, 1.0, std::sqrt(2.0));
    const auto min_it = std::min_element(
        pts.begin(), pts.end(), [](const AllanPoint& a, const AllanPoint& b) { return a.adev < b.adev; });
    const auto i = static_cast<std::size_t>(min_it - pts.begin());
    if (i > 0 && i + 1 < pts.size() && std::abs(local[i]) < 0.3)
        t.bias_instability =
            AllanTerm{min_it->adev / 0.664, min_it->tau_s, min_it->adev, min_it->tau_s, min_it->tau_s};
    else
        t.warnings.push_back("no flat minimum inside the tau range: bias instability not read");
    for (const auto& p : pts)
        if (p.clusters < 8) {
            t.warnings.push_back(
                fmt::format("record too short for tau >= {:g} s ({:g} s of data, fewer than 8 "
                            "clusters): the long-tau end is unreliable",
                            p.tau_s, record_s));
            break;
        }
    return t;
}

}  // namespace hilgate::identify
