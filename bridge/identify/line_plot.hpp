#pragma once
// A small inline-SVG x-y plot (linear or log axes) for the identify report.
#include <string>
#include <vector>

namespace hilgate::identify {

struct PlotLine {
    std::vector<double> x, y;
    std::string colour;
    std::string label;
    bool dots = false;  // markers instead of a line
    bool dashed = false;
};

struct PlotAxes {
    std::string title, x_label, y_label;
    bool log_x = false, log_y = false;
};

std::string line_plot(const PlotAxes& axes, const std::vector<PlotLine>& lines);

}  // namespace hilgate::identify
