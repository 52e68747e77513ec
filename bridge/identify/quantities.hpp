#pragma once
// The identified quantities of an output as one list (name, estimate, the bench's key): grading, the JSON
// and the emitted model all read it, so a quantity is named in one place.
#include <string>
#include <vector>

#include "bridge/identify/dynamics.hpp"

namespace hilgate::identify {

struct OutputReport;

struct Quantity {
    std::string name;  // time_constant_s, omega_radps, zeta, white_sigma, gm_sigma, gm_tau_s, ...
    Estimate estimate;
    std::string key;  // the [[sensor]] key it sets, "" when the bench has none
};

std::vector<Quantity> quantities(const OutputReport& r);

}  // namespace hilgate::identify
