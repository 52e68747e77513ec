#pragma once
// Inline SVG plots of one parameter for the HTML report, drawn from the min/max buckets: measured vs
// reference with the +-k sigma band, the residual against its gate, and the health timeline, with the fault
// windows and detections marked. Pure: strings out, no I/O.
#include <string>
#include <string_view>
#include <vector>

#include "bridge/report/run_data.hpp"

namespace hilgate::report {

std::string escape(std::string_view text);  // for HTML and SVG text and attributes

// "Nice" tick values covering [lo, hi] (1, 2, 5 x 10^n steps), about `count` of them.
std::vector<double> nice_ticks(double lo, double hi, int count);

std::string value_plot(const RunData& run, const ParameterData& p);
std::string residual_plot(const RunData& run, const ParameterData& p);
std::string health_strip(const RunData& run, const ParameterData& p);
// A stimulus quantity: commanded and applied (its readback), and the measured values of the parameters it feeds.
std::string stimulus_plot(const RunData& run, const StimulusSeries& s);

}  // namespace hilgate::report
