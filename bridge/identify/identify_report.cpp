#include "bridge/identify/identify_report.hpp"

#include <fmt/format.h>

#include <cmath>

#include "bridge/identify/line_plot.hpp"
#include "bridge/report/svg_plot.hpp"

namespace hilgate::identify {
namespace {

using report::escape;

// A fitted slope line across the plotted tau range and its read-off point.
void add_term(std::vector<PlotLine>& lines, const std::optional<AllanTerm>& t, double slope,
              const std::string& name, const std::string& colour, double tau_lo, double tau_hi) {
    if (!t) return;
    auto at = [&](double tau) { return t->read_adev * std::pow(tau / t->read_tau_s, slope); };
    lines.push_back({{tau_lo, tau_hi}, {at(tau_lo), at(tau_hi)}, colour, name, false, true});
    lines.push_back({{t->read_tau_s}, {t->read_adev}, colour, "", true, false});
}

std::string allan_plot(const OutputReport& r) {
    if (r.allan.empty()) return "<p>No Allan deviation (too few samples).</p>";
    PlotLine adev{{}, {}, "#1f77b4", "ADEV", false, false}, lo{{}, {}, "#aaa", "95 % interval", false, true},
        hi{{}, {}, "#aaa", "", false, true};
    for (const auto& p : r.allan) {
        adev.x.push_back(p.tau_s), adev.y.push_back(p.adev);
        lo.x.push_back(p.tau_s), lo.y.push_back(p.ci_low);
        hi.x.push_back(p.tau_s), hi.y.push_back(p.ci_high);
    }
    std::vector<PlotLine> lines{adev, lo, hi};
    const double a = r.allan.front().tau_s, b = r.allan.back().tau_s;
    add_term(lines, r.terms.white, -0.5, "white (N at 1 s)", "#d62728", a, b);
    add_term(lines, r.terms.random_walk, 0.5, "random walk (K at 3 s)", "#2ca02c", a, b);
    add_term(lines, r.terms.quantisation, -1.0, "quantisation", "#9467bd", a, b);
    add_term(lines, r.terms.rate_ramp, 1.0, "rate ramp", "#8c564b", a, b);
    if (r.terms.bias_instability)
        lines.push_back({{r.terms.bias_instability->read_tau_s},
                         {r.terms.bias_instability->read_adev},
                         "#ff7f0e",
                         "flat minimum (B x 0.664)",
                         true,
                         false});
    return line_plot({"Allan deviation of the " + std::string(r.spec.raw ? "raw output" : "error"), "tau (s)",
                      "ADEV (" + r.spec.unit + ")", true, true},
                     lines);
}

std::optional<double> configured(const OutputReport& r, std::string_view ChannelKeys::*key) {
    if (!r.spec.keys || !r.spec.configured || (r.spec.keys->*key).empty()) return std::nullopt;
    const auto it = r.spec.configured->find(r.spec.keys->*key);
    return it == r.spec.configured->end() ? std::nullopt : std::optional<double>(it->second);
}

std::string step_plot(const OutputReport& r) {
    const Dynamics& d = r.dynamics;
    if (!d.identifiable) return "<p>" + escape(d.reason) + "</p>";
    const double settle =
        d.time_constant_s ? d.time_constant_s->value : 1 / (d.zeta->value * d.omega_radps->value);
    const auto n = static_cast<std::size_t>(std::max(20.0, std::ceil(8 * settle / r.ts)));
    std::vector<PlotLine> lines;
    std::vector<double> t(n);
    for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(k) * r.ts;
    if (d.step) {
        PlotLine m{{}, {}, "#1f77b4", "measured", false, false};
        const std::size_t from = d.step->index - 1;
        const double pre = r.measured[from];
        for (std::size_t k = 0; k < n && from + k < r.measured.size(); ++k) {
            m.x.push_back(t[k]);
            m.y.push_back((r.measured[from + k] - pre) / d.step->amplitude);
        }
        lines.push_back(m);
    }
    const double tc = d.time_constant_s ? d.time_constant_s->value : 0;
    const double om = d.omega_radps ? d.omega_radps->value : 0, ze = d.zeta ? d.zeta->value : 0;
    PlotLine ident{t, continuous_step(d.order, tc, om, ze, r.ts, n), "#d62728", "identified", false, false};
    for (std::size_t k = 0; k < n; ++k)
        ident.y[k] = k * r.ts < d.delay_s.value ? 0 : ident.y[k - d.delay_samples];
    lines.push_back(ident);
    const auto ct = configured(r, &ChannelKeys::time_constant), co = configured(r, &ChannelKeys::omega),
               cz = configured(r, &ChannelKeys::zeta);
    if ((d.order == 1 && ct) || (d.order == 2 && co && cz))
        lines.push_back({t, continuous_step(d.order, ct.value_or(0), co.value_or(0), cz.value_or(0), r.ts, n),
                         "#2ca02c", "configured", false, true});
    return line_plot(
        {d.step ? "Step response (the largest step of the truth)" : "Step response (no step in the data)",
         "t after the step (s)", "normalised output", false, false},
        lines);
}

std::string acf_plot(const OutputReport& r) {
    const ErrorModel& e = r.errors;
    if (e.acf.empty()) return "<p>No autocorrelation (too few blocks).</p>";
    std::vector<PlotLine> lines{{e.acf_lag_s, e.acf, "#1f77b4", "slow error", false, false}};
    if (e.gm_tau_s) {
        PlotLine fit{e.acf_lag_s, {},  "#d62728", fmt::format("exp(-lag / {:.3g} s)", e.gm_tau_s->value),
                     false,       true};
        for (double l : e.acf_lag_s) fit.y.push_back(std::exp(-l / e.gm_tau_s->value));
        lines.push_back(fit);
    }
    return line_plot(
        {"Autocorrelation of the slow error (block means)", "lag (s)", "R(lag) / R(0)", false, false}, lines);
}

std::string quantity_table(const OutputReport& r) {
    std::string s = "<table><tr><th>quantity</th><th>value</th><th>95 % interval</th><th>bench key</th></tr>";
    for (const auto& q : quantities(r))
        s += fmt::format("<tr><td>{}</td><td>{:.6g}</td><td>[{:.6g}, {:.6g}]</td><td>{}</td></tr>",
                         escape(q.name), q.estimate.value, q.estimate.ci_low, q.estimate.ci_high,
                         escape(q.key));
    return s + "</table>";
}

std::string grade_table(const OutputReport& r) {
    if (r.grades.empty())
        return "<p>Nothing to grade: no configured model and no seed range for this output.</p>";
    std::string s =
        "<table><tr><th>verdict</th><th>parameter</th><th>value</th><th>against</th><th>expected / "
        "range</th><th>margin</th><th>source</th></tr>";
    for (const auto& g : r.grades) {
        const std::string target = g.expected ? fmt::format("{:.6g}", *g.expected)
                                              : fmt::format("{:g} .. {:g}", *g.range_lo, *g.range_hi);
        s += fmt::format(
            "<tr class=\"{0}\"><td>{0}</td><td>{1}</td><td>{2:.6g}</td><td>{3}</td><td>{4}</td>"
            "<td>{5:.3g}</td><td>{6}</td></tr>",
            to_string(g.verdict), escape(g.parameter), g.value, g.against, target, g.margin,
            escape(g.source));
    }
    return s + "</table>";
}

}  // namespace

std::string_view section_style() {
    return ".identify table{border-collapse:collapse;margin:1em 0}.identify td,.identify th{border:1px solid #ccc;"
           "padding:2px 8px}.identify .PASS td:first-child{background:#cfc}.identify .MARGINAL td:first-child{"
           "background:#ffc}.identify .FAIL td:first-child{background:#fcc}.identify .warn{color:#a60;"
           "background:none}";
}

std::string html_section(const OutputReport& r) {
    std::string s = fmt::format("<section class=\"identify\"><h2>{}.{}</h2><p>{} samples every {:g} s{}</p>",
                                escape(r.spec.sensor), escape(r.spec.output), r.samples, r.ts,
                                r.spec.type.empty() ? "" : ", type " + escape(r.spec.type));
    s += grade_table(r) + quantity_table(r);
    for (const auto& w : r.warnings) s += "<p class=\"warn\">" + escape(w) + "</p>";
    s += "<div>" + allan_plot(r) + "</div><div>" + step_plot(r) + "</div><div>" + acf_plot(r) +
         "</div></section>";
    return s;
}

std::string html_report(const std::string& input, const std::vector<OutputReport>& reports) {
    std::string s =
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>hilgate identify: " + escape(input) +
        "</title><style>body{font-family:sans-serif;margin:2em}" + std::string(section_style()) +
        "</style></head><body><h1>hilgate identify: " +
        escape(input) + "</h1>";
    for (const auto& r : reports) s += html_section(r);
    return s + "</body></html>\n";
}

}  // namespace hilgate::identify
