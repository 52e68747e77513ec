#pragma once
// Dynamics of a sensor channel from its output against its truth: an ARX model (first-order lag or second
// order, with a pure delay) fitted by least squares and refined by instrumental variables, so noise entering
// before the link does not bias the poles; z-poles are mapped to s. Pure: spans in, values out.
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace hilgate::identify {

inline constexpr std::string_view kNoExcitation =
    "not identifiable: the truth has no excitation at these frequencies";

struct Estimate {
    double value = 0;
    double std_error = 0;
    double ci_low = 0;  // 95 %: value -/+ 1.96 standard errors
    double ci_high = 0;
};
Estimate make_estimate(double value, double std_error);

// The largest step of the truth, read directly off the response (a cross-check of the fit).
struct StepCheck {
    double t_step_s = 0;
    double amplitude = 0;
    std::size_t index = 0;                                            // sample at which the truth has stepped
    std::optional<double> overshoot, peak_time_s, zeta, omega_radps;  // second order, 0 < zeta < 1
    std::optional<double> time_constant_s;                            // first order: 63 % rise
};

struct Dynamics {
    int order = 0;  // 1: T y' + y = u; 2: y'' + 2 zeta omega y' + omega^2 y = omega^2 u
    bool identifiable = false;
    std::string reason;  // kNoExcitation and why, when not identifiable
    std::optional<Estimate> time_constant_s, omega_radps, zeta;
    Estimate delay_s;
    double fit_percent = 0;  // 100 (1 - |y - y_model| / |y - mean y|), the model simulated from the truth
    double residual_sigma = 0;
    std::optional<StepCheck> step;
    // The discrete model for simulation: y_k = sum a_i y_{k-i} + sum b_j u_{k-d-j}, DC gain 1.
    std::vector<double> a, b;
    int delay_samples = 0;
};

// order 0 chooses: second order when it has complex poles and fits clearly better than the first.
Dynamics identify_dynamics(std::span<const double> truth, std::span<const double> y, double ts, int order);

// The identified link's response to the truth, starting settled at truth[0] (the channel's own start).
std::vector<double> simulate_link(const Dynamics& d, std::span<const double> truth);

// Response of the continuous link (T or omega, zeta) to a unit step, sampled every ts for n samples.
std::vector<double> continuous_step(int order, double time_constant_s, double omega, double zeta, double ts,
                                    std::size_t n);

std::optional<StepCheck> step_check(std::span<const double> truth, std::span<const double> y, double ts,
                                    int order);

}  // namespace hilgate::identify
