#include "bridge/identify/line_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "bridge/report/svg_plot.hpp"

namespace hilgate::identify {
namespace {

constexpr double kW = 640, kH = 300, kLeft = 70, kRight = 150, kTop = 28, kBottom = 40;

struct Axis {
    bool log = false;
    double lo = 0, hi = 1;
    double to(double v) const { return log ? std::log10(v) : v; }
    double frac(double v) const { return hi > lo ? (to(v) - lo) / (hi - lo) : 0.5; }
    std::vector<double> ticks() const {
        if (!log) return report::nice_ticks(lo, hi, 6);
        std::vector<double> t;
        for (double e = std::ceil(lo); e <= hi; e += 1) t.push_back(std::pow(10.0, e));
        return t;
    }
};

bool usable(const Axis& a, double v) {
    return std::isfinite(v) && (!a.log || v > 0);
}

Axis make_axis(const std::vector<PlotLine>& lines, bool log, bool is_x) {
    Axis a{log, std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest()};
    for (const auto& l : lines)
        for (double v : is_x ? l.x : l.y)
            if (usable(a, v)) a.lo = std::min(a.lo, a.to(v)), a.hi = std::max(a.hi, a.to(v));
    if (a.lo > a.hi) a.lo = 0, a.hi = 1;
    if (a.hi - a.lo < 1e-12) a.lo -= 0.5, a.hi += 0.5;
    if (log) a.lo = std::floor(a.lo), a.hi = std::ceil(a.hi);
    return a;
}

std::string path_of(const PlotLine& l, const Axis& ax, const Axis& ay) {
    std::string d;
    const double w = kW - kLeft - kRight, h = kH - kTop - kBottom;
    for (std::size_t i = 0; i < l.x.size() && i < l.y.size(); ++i) {
        if (!usable(ax, l.x[i]) || !usable(ay, l.y[i])) continue;
        const double px = kLeft + ax.frac(l.x[i]) * w, py = kTop + (1 - ay.frac(l.y[i])) * h;
        if (l.dots)
            d += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3\" fill=\"{}\"/>", px, py, l.colour);
        else
            d += fmt::format("{}{:.1f},{:.1f}", d.empty() ? "M" : " L", px, py);
    }
    if (l.dots || d.empty()) return d;
    return fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\"{}/>", d, l.colour,
                       l.dashed ? " stroke-dasharray=\"5,3\"" : "");
}

std::string tick_label(double v) {
    return fmt::format("{:.3g}", v);
}

}  // namespace

std::string line_plot(const PlotAxes& axes, const std::vector<PlotLine>& lines) {
    const Axis ax = make_axis(lines, axes.log_x, true), ay = make_axis(lines, axes.log_y, false);
    const double w = kW - kLeft - kRight, h = kH - kTop - kBottom;
    std::string s = fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" "
        "font-family=\"sans-serif\" font-size=\"11\">",
        kW, kH);
    s += fmt::format("<text x=\"{}\" y=\"16\" font-weight=\"bold\">{}</text>", kLeft,
                     report::escape(axes.title));
    s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#999\"/>",
                     kLeft, kTop, w, h);
    for (double t : ax.ticks()) {
        const double px = kLeft + ax.frac(t) * w;
        s += fmt::format(
            "<line x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{1}\" y2=\"{2}\" stroke=\"#eee\"/>"
            "<text x=\"{0:.1f}\" y=\"{3}\" text-anchor=\"middle\">{4}</text>",
            px, kTop, kTop + h, kTop + h + 14, tick_label(t));
    }
    for (double t : ay.ticks()) {
        const double py = kTop + (1 - ay.frac(t)) * h;
        s += fmt::format(
            "<line x1=\"{0}\" x2=\"{1}\" y1=\"{2:.1f}\" y2=\"{2:.1f}\" stroke=\"#eee\"/>"
            "<text x=\"{3}\" y=\"{2:.1f}\" text-anchor=\"end\">{4}</text>",
            kLeft, kLeft + w, py, kLeft - 4, tick_label(t));
    }
    s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>", kLeft + w / 2, kH - 6,
                     report::escape(axes.x_label));
    s += fmt::format(
        "<text x=\"12\" y=\"{0}\" transform=\"rotate(-90 12 {0})\" text-anchor=\"middle\">{1}</text>",
        kTop + h / 2, report::escape(axes.y_label));
    for (std::size_t i = 0; i < lines.size(); ++i) {
        s += path_of(lines[i], ax, ay);
        if (lines[i].label.empty()) continue;
        const double y = kTop + 10 + 16 * static_cast<double>(i);
        s += fmt::format(
            "<rect x=\"{}\" y=\"{:.0f}\" width=\"12\" height=\"3\" fill=\"{}\"/>"
            "<text x=\"{}\" y=\"{:.0f}\">{}</text>",
            kLeft + w + 8, y - 3, lines[i].colour, kLeft + w + 24, y, report::escape(lines[i].label));
    }
    return s + "</svg>";
}

}  // namespace hilgate::identify
