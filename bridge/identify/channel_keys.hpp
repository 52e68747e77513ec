#pragma once
// What the bench calls each identified quantity of a sensor output: the truth it measures, the link's order
// and the [[sensor]] keys of its dynamics and errors. One row per (type, output) the seed models.
#include <optional>
#include <string_view>

namespace hilgate::identify {

struct ChannelKeys {
    std::string_view type, output;
    std::string_view truth;  // truth quantity (simulate's truth.<name>), "" when the truth is geometric
    int order;               // 1 first-order lag, 2 second order
    std::string_view time_constant, omega, zeta;
    std::string_view noise_sigma, markov_sigma, markov_tau, bias_sigma;
    std::string_view bias_percent, noise_percent;  // percent-of-truth parts (scale factor, sigma slope)
    int sigma_degree;  // sigma against the truth in bins: -1 none, 1 linear (percent), 2 baro quadratic
    double x_scale;    // truth units to bin units (m -> km for the barometric altimeter)
};

const ChannelKeys* find_channel_keys(std::string_view type, std::string_view output);

}  // namespace hilgate::identify
