#pragma once
// The HTML report of `hilgate identify --report`: per output the Allan plot (log-log, interval band, fitted
// slope lines and their read-off points), the step response measured vs identified vs configured, the slow
// error's autocorrelation and the grades. Pure: strings out.
#include <string>
#include <string_view>
#include <vector>

#include "bridge/identify/identify.hpp"
#include "bridge/identify/quantities.hpp"

namespace hilgate::identify {

std::string html_report(const std::string& input, const std::vector<OutputReport>& reports);
// The section for one output (also what a run report embeds), and the style rules it needs.
std::string html_section(const OutputReport& r);
std::string_view section_style();

}  // namespace hilgate::identify
