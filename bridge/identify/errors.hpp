#pragma once
// The error model of a channel from its output, its truth and the identified link's response to the truth:
// bias and scale factor (regression on the truth), the fast fluctuation's sigma, a first-order Gauss-Markov
// sigma and tau (AR(1) on block means), and sigma against the truth in bins (the barometric altimeter's
// sigma_H0 + aH + bH^2, the range sensors' percent of range). Pure: spans in, values out.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "bridge/identify/dynamics.hpp"

namespace hilgate::identify {

// sigma = c0 + c1 x + c2 x^2 over bins of x = truth * x_scale.
struct SigmaFit {
    std::vector<double> centre, sigma;
    std::vector<long long> count;
    std::vector<Estimate> coeff;
};

struct ErrorModel {
    Estimate bias;                         // error at zero truth (intercept)
    std::optional<Estimate> scale_factor;  // d(error)/d(truth), when the truth spans a range
    double mean_error = 0;
    Estimate white_sigma;  // the fast fluctuation at the output
    std::optional<Estimate> gm_sigma, gm_tau_s;
    std::optional<SigmaFit> sigma_vs_truth;
    std::vector<double> acf_lag_s, acf;  // autocorrelation of the slow error
    std::vector<double> residual;        // output - link(truth) - bias - scale * truth: the Allan input
    std::vector<std::string> warnings;
};

struct ErrorOptions {
    double settle_s = 0;    // the link's time scale (T, or 1 / (zeta omega)): the fast-slow split is above it
    int sigma_degree = -1;  // -1 no bins, 1 linear, 2 quadratic
    double x_scale = 1;     // truth units per bin unit (0.001: m -> km)
};

ErrorModel identify_errors(std::span<const double> truth, std::span<const double> y,
                           std::span<const double> model, double ts, const ErrorOptions& options);

}  // namespace hilgate::identify
