#include "bridge/report/svg_plot.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <functional>

namespace hilgate::report {

namespace {

constexpr double kWidth = 960, kLeft = 78, kRight = 12, kTop = 8, kBottom = 22;

struct Frame {
    double t0, t1, v0, v1, height;
    double px(double t) const { return kLeft + (t - t0) / (t1 - t0) * (kWidth - kLeft - kRight); }
    double py(double v) const {
        const double c = std::clamp(v, v0, v1);  // clipped values sit on the frame's edge
        return kTop + (v1 - c) / (v1 - v0) * (height - kTop - kBottom);
    }
    double bottom() const { return height - kBottom; }
};

std::string open_svg(const Frame& f, std::string_view label) {
    return fmt::format(
        R"(<svg xmlns="http://www.w3.org/2000/svg" class="plot" viewBox="0 0 {0} {1}" width="{0}" height="{1}" role="img" aria-label="{2}">)",
        kWidth, f.height, escape(label));
}

std::string axes(const Frame& f, bool y_labels) {
    std::string s =
        fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" class="frame"/>)", kLeft,
                    kTop, kWidth - kLeft - kRight, f.bottom() - kTop);
    for (double t : nice_ticks(f.t0, f.t1, 10)) {
        if (t < f.t0 || t > f.t1) continue;
        s += fmt::format(R"(<line x1="{0:.1f}" x2="{0:.1f}" y1="{1:.1f}" y2="{2:.1f}" class="grid"/>)",
                         f.px(t), kTop, f.bottom());
        s += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" class="tx">{:g}</text>)", f.px(t), f.height - 6, t);
    }
    if (!y_labels) return s;
    for (double v : nice_ticks(f.v0, f.v1, 4)) {
        if (v < f.v0 || v > f.v1) continue;
        s += fmt::format(R"(<line x1="{0:.1f}" x2="{1:.1f}" y1="{2:.1f}" y2="{2:.1f}" class="grid"/>)", kLeft,
                         kWidth - kRight, f.py(v));
        s +=
            fmt::format(R"(<text x="{:.1f}" y="{:.1f}" class="ty">{:.6g}</text>)", kLeft - 4, f.py(v) + 4, v);
    }
    return s;
}

// Closed envelopes (upper edge forward, lower edge back) over each run of non-empty buckets.
std::string envelope(const RunData& run, const ParameterData& p, const Frame& f, std::string_view css,
                     const std::function<std::pair<double, double>(const Bucket&)>& lo_hi) {
    std::string d;
    const auto& b = p.buckets;
    const double w = (run.t1_s - run.t0_s) / static_cast<double>(b.size());
    for (std::size_t i = 0; i < b.size();) {
        if (b[i].n == 0) {
            ++i;
            continue;
        }
        std::size_t j = i;
        while (j < b.size() && b[j].n > 0) ++j;
        for (std::size_t k = i; k < j; ++k)
            d += fmt::format("{}{:.1f},{:.1f}", k == i ? 'M' : 'L', f.px(run.time_of(k) + 0.5 * w),
                             f.py(lo_hi(b[k]).second));
        for (std::size_t k = j; k-- > i;)
            d += fmt::format("L{:.1f},{:.1f}", f.px(run.time_of(k) + 0.5 * w), f.py(lo_hi(b[k]).first));
        d += 'Z';
        i = j;
    }
    return d.empty() ? "" : fmt::format(R"(<path class="{}" d="{}"/>)", css, d);
}

std::string fault_marks(const RunData& run, const ParameterData& p, const Frame& f) {
    std::string s;
    for (const auto& w : run.windows) {
        if (w.target != p.info.model) continue;
        const double x0 = f.px(std::max(w.start_s, f.t0)), x1 = f.px(std::min(w.end_s.value_or(f.t1), f.t1));
        s += fmt::format(
            R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" class="fault"><title>{}</title></rect>)",
            x0, kTop, std::max(1.0, x1 - x0), f.bottom() - kTop, escape(w.name + " (" + w.type + ")"));
    }
    for (const auto& o : run.outcomes) {
        if (o.parameter != p.info.name || !o.detected_s) continue;
        s += fmt::format(
            R"(<line x1="{0:.1f}" x2="{0:.1f}" y1="{1:.1f}" y2="{2:.1f}" class="detect"><title>{3} detected after {4:.2f} s</title></line>)",
            f.px(*o.detected_s), kTop, f.bottom(), escape(o.name), *o.detected_s - o.start_s);
    }
    return s;
}

std::pair<double, double> range_of(const std::vector<Bucket>& b,
                                   const std::function<std::pair<double, double>(const Bucket&)>& lo_hi) {
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& x : b) {
        if (x.n == 0) continue;
        const auto [l, h] = lo_hi(x);
        if (std::isfinite(l)) lo = std::min(lo, l);
        if (std::isfinite(h)) hi = std::max(hi, h);
    }
    if (!std::isfinite(lo) || !std::isfinite(hi)) return {0, 1};
    const double pad = std::max(1e-9, 0.05 * (hi - lo));
    return {lo - pad, hi + pad};
}

std::string css_of(std::string_view health) {
    std::string out;
    for (char c : health)
        out += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : (c >= 'a' && c <= 'z' ? c : '-');
    return out;
}

}  // namespace

std::string escape(std::string_view text) {
    std::string out;
    for (char c : text) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

std::vector<double> nice_ticks(double lo, double hi, int count) {
    if (!(hi > lo) || count < 1) return {lo};
    const double raw = (hi - lo) / count, mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * mag >= raw) {
            step = m * mag;
            break;
        }
    std::vector<double> ticks;
    for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step && ticks.size() < 100; v += step)
        ticks.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
    return ticks;
}

std::string value_plot(const RunData& run, const ParameterData& p) {
    const auto measured = [](const Bucket& b) { return std::pair{b.measured_min, b.measured_max}; };
    const auto band = [](const Bucket& b) { return std::pair{b.band_lo, b.band_hi}; };
    const auto expected = [](const Bucket& b) { return std::pair{b.expected_min, b.expected_max}; };
    const auto m = range_of(p.buckets, measured), e = range_of(p.buckets, band);
    const Frame f{run.t0_s, run.t1_s, std::min(m.first, e.first), std::max(m.second, e.second), 230};
    std::string s = open_svg(f, p.info.name + ": measured and reference");
    s += axes(f, true) + fault_marks(run, p, f);
    s += envelope(run, p, f, "band", band) + envelope(run, p, f, "expected", expected) +
         envelope(run, p, f, "measured", measured);
    return s + "</svg>";
}

std::string residual_plot(const RunData& run, const ParameterData& p) {
    double gate = 0, peak = 0;
    for (const auto& b : p.buckets)
        if (b.n)
            gate = std::max(gate, b.gate_max),
            peak = std::max({peak, std::abs(b.residual_min), std::abs(b.residual_max)});
    // Large fault residuals are clipped at a few gates so the band stays readable.
    const double lim = gate > 0 ? std::min(std::max(peak, gate) * 1.1, 4 * gate) : std::max(peak * 1.1, 1e-9);
    const Frame f{run.t0_s, run.t1_s, -lim, lim, 150};
    std::string s = open_svg(f, p.info.name + ": residual");
    s += axes(f, true) + fault_marks(run, p, f);
    s += envelope(run, p, f, "band", [](const Bucket& b) { return std::pair{-b.gate_max, b.gate_max}; });
    s += envelope(run, p, f, "residual", [](const Bucket& b) {
        return std::pair{b.residual_min, b.residual_max};
    });
    return s + "</svg>";
}

std::string health_strip(const RunData& run, const ParameterData& p) {
    const Frame f{run.t0_s, run.t1_s, 0, 1, 52};
    std::string s = open_svg(f, p.info.name + ": health");
    s += axes(f, false);
    std::string state = "OK";
    double since = run.t0_s;
    const auto span = [&](double until) {
        if (until <= since) return;
        s += fmt::format(
            R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" class="h-{}"><title>{} {:.2f}-{:.2f} s</title></rect>)",
            f.px(since), kTop, std::max(0.5, f.px(until) - f.px(since)), f.bottom() - kTop, css_of(state),
            escape(state), since, until);
    };
    for (const auto& t : p.transitions) {
        span(t.t_s);
        state = t.to, since = t.t_s;
    }
    span(run.t1_s);
    return s + fault_marks(run, p, f) + "</svg>";
}

std::string stimulus_plot(const RunData& run, const StimulusSeries& s) {
    std::vector<const ParameterData*> fed;
    for (const auto& name : s.feeds)
        for (const auto& p : run.parameters)
            if (p.info.name == name) fed.push_back(&p);
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = 0; i < s.t_s.size(); ++i)
        lo = std::min({lo, s.commanded[i], s.actual[i]}), hi = std::max({hi, s.commanded[i], s.actual[i]});
    for (const auto* p : fed) {
        const auto [l, h] = range_of(p->buckets, [](const Bucket& b) { return std::pair{b.measured_min, b.measured_max}; });
        lo = std::min(lo, l), hi = std::max(hi, h);
    }
    if (!std::isfinite(lo) || !(hi > lo)) lo = std::isfinite(lo) ? lo - 1 : 0, hi = lo + 2;
    const Frame f{run.t0_s, run.t1_s, lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo), 230};
    std::string out = open_svg(f, s.device + "." + s.quantity + ": commanded, applied, measured");
    out += axes(f, true);
    const auto line = [&](const std::vector<double>& v, std::string_view css) {
        std::string d;
        for (std::size_t i = 0; i < s.t_s.size(); ++i)
            d += fmt::format("{}{:.1f},{:.1f}", i ? 'L' : 'M', f.px(s.t_s[i]), f.py(v[i]));
        return d.empty() ? std::string() : fmt::format(R"(<path class="{}" d="{}"/>)", css, d);
    };
    for (const auto* p : fed)
        out += envelope(run, *p, f, "measured", [](const Bucket& b) { return std::pair{b.measured_min, b.measured_max}; });
    out += line(s.commanded, "commanded") + line(s.actual, "applied");
    return out + "</svg>";
}

}  // namespace hilgate::report
