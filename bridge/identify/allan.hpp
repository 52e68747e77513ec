#pragma once
// Overlapping Allan deviation (IEEE Std 952 / 1554) on an octave tau grid, with a chi-squared interval per
// tau, and the noise terms read from the fitted slopes of the log-log curve. Pure: spans in, values out.
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace hilgate::identify {

struct AllanPoint {
    double tau_s = 0;
    double adev = 0;
    double ci_low = 0;  // 95 % interval from chi-squared with edf = N/m - 1
    double ci_high = 0;
    long long n = 0;      // terms in the overlapping sum (N_phase - 2m)
    double clusters = 0;  // independent clusters N/m: the long-tau end has few
};

// Overlapping ADEV of the rate-like series y sampled every tau0_s, at m = 1, 2, 4, ... while 2m <= y.size().
// Constant offsets do not change the result; an empty vector for fewer than 2 samples.
std::vector<AllanPoint> overlapping_adev(std::span<const double> y, double tau0_s);

// One noise term read off a fitted line of known slope: the value and where it was read.
struct AllanTerm {
    double value = 0;
    double read_tau_s = 0;  // tau the value is read at (1 s for N, 3 s for K, ...)
    double read_adev = 0;   // the fitted line's ADEV there (the plot's read-off point)
    double fit_from_s = 0;  // the tau range the line was fitted on
    double fit_to_s = 0;
};

struct AllanTerms {
    std::optional<AllanTerm> quantisation;      // slope -1: sigma = sqrt(3) Q / tau
    std::optional<AllanTerm> white;             // slope -1/2: N at tau = 1 s (unit*sqrt(s) = unit/sqrt(Hz))
    std::optional<AllanTerm> bias_instability;  // flat minimum / 0.664
    std::optional<AllanTerm> random_walk;       // slope +1/2: K at tau = 3 s (unit/sqrt(s))
    std::optional<AllanTerm> rate_ramp;         // slope +1: sigma = R tau / sqrt(2)
    std::vector<std::string> warnings;          // too few clusters at the long end, no flat part, ...
};

// Fits each slope on the points whose local slope is within 0.2 of it (weights: the points' edf).
AllanTerms read_noise_terms(std::span<const AllanPoint> points, double record_s);

// Quantile of the chi-squared distribution with nu (> 0, real) degrees of freedom.
double chi_squared_quantile(double p, double nu);

}  // namespace hilgate::identify
