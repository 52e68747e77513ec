// The step cross-check: overshoot and peak time (second order) or the 63 % rise (first order) read directly
// off the largest clean step of the truth.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "bridge/identify/dynamics.hpp"

namespace hilgate::identify {
namespace {

struct StepWindow {
    std::size_t at = 0, after = 0, before = 0;
    double amplitude = 0;
};

// The largest one-sample jump of the truth, with the truth flat (1 % of the jump) before and after it.
std::optional<StepWindow> find_step(std::span<const double> u) {
    std::size_t at = 0;
    double best = 0;
    for (std::size_t k = 1; k < u.size(); ++k)
        if (std::abs(u[k] - u[k - 1]) > best) best = std::abs(u[k] - u[k - 1]), at = k;
    if (best <= 0) return std::nullopt;
    StepWindow w{at, 0, 0, u[at] - u[at - 1]};
    const double tol = 0.01 * std::abs(w.amplitude);
    while (at + w.after + 1 < u.size() && std::abs(u[at + w.after + 1] - u[at]) <= tol) ++w.after;
    while (w.before + 1 < at && std::abs(u[at - 2 - w.before] - u[at - 1]) <= tol && w.before < 50)
        ++w.before;
    if (w.after < 20 || w.before < 5) return std::nullopt;
    return w;
}

}  // namespace

std::optional<StepCheck> step_check(std::span<const double> truth, std::span<const double> y, double ts,
                                    int order) {
    const auto w = find_step(truth);
    if (!w) return std::nullopt;
    double pre = 0, pre2 = 0;
    for (std::size_t k = w->at - 1 - w->before; k < w->at; ++k) pre += y[k], pre2 += y[k] * y[k];
    const double count = static_cast<double>(w->before + 1);
    pre /= count;
    const double noise = std::sqrt(std::max(0.0, pre2 / count - pre * pre));
    if (std::abs(w->amplitude) < 20 * noise) return std::nullopt;
    // The zero-order hold applies the new input over the interval before sample `at`.
    std::vector<double> e;
    for (std::size_t j = 0; j <= w->after; ++j) e.push_back((y[w->at - 1 + j] - pre) / w->amplitude);
    StepCheck s;
    s.index = w->at;
    s.t_step_s = static_cast<double>(w->at - 1) * ts;
    s.amplitude = w->amplitude;
    if (order == 2) {
        const auto peak = std::max_element(e.begin(), e.end());
        const double os = *peak - 1;
        if (os > 0.01 && peak + 1 != e.end()) {
            const double l = std::log(os);
            const double zeta = -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
            const double tp = static_cast<double>(peak - e.begin()) * ts;
            s.overshoot = os;
            s.peak_time_s = tp;
            s.zeta = zeta;
            s.omega_radps = std::numbers::pi / (tp * std::sqrt(1 - zeta * zeta));
        }
    } else {
        const double target = 1 - std::exp(-1.0);
        for (std::size_t j = 1; j < e.size(); ++j)
            if (e[j] >= target && e[j] > e[j - 1]) {
                s.time_constant_s =
                    (static_cast<double>(j - 1) + (target - e[j - 1]) / (e[j] - e[j - 1])) * ts;
                break;
            }
    }
    return s;
}

}  // namespace hilgate::identify
