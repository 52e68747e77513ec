#include "bridge/report/html_report.hpp"

#include "bridge/validate/ground_distance.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <set>

#include "bridge/report/svg_plot.hpp"

namespace hilgate::report {

namespace {

constexpr std::string_view kStyle = R"(
body{font:14px/1.4 system-ui,sans-serif;margin:24px;color:#222;background:#fff}
h1{font-size:22px;margin:0 0 6px}h2{font-size:18px;margin:28px 0 8px;border-bottom:1px solid #ccc}
h3{font-size:15px;margin:22px 0 4px}table{border-collapse:collapse;margin:6px 0}
td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}th{background:#f2f2f2}td.n{text-align:right}
.pass{color:#fff;background:#2a7d2a}.fail{color:#fff;background:#b22}.warn{background:#fd5}
.badge{padding:2px 10px;border-radius:4px;font-weight:bold}
svg.plot{display:block;max-width:100%;height:auto}
.frame{fill:#fcfcfc;stroke:#999}.grid{stroke:#e4e4e4}.tx{font-size:11px;text-anchor:middle;fill:#555}
.ty{font-size:11px;text-anchor:end;fill:#555}.band{fill:#9cc3ea;fill-opacity:.45;stroke:none}
.expected{fill:#1f5fa8;stroke:#1f5fa8;stroke-width:1}.measured{fill:#d2691e;stroke:#d2691e;stroke-width:1}
.residual{fill:#6b3fa0;stroke:#6b3fa0;stroke-width:1}.fault{fill:#e33;fill-opacity:.13;stroke:none}
.detect{stroke:#b00;stroke-width:2;stroke-dasharray:4 3}.h-ok{fill:#4caf50}.h-suspect{fill:#f0a020}
.h-failed{fill:#d32f2f}.commanded{fill:none;stroke:#777;stroke-width:1.2;stroke-dasharray:5 3}
.applied{fill:none;stroke:#1f5fa8;stroke-width:1.4}.legend span{display:inline-block;margin-right:14px}
.sw{display:inline-block;width:12px;height:12px;vertical-align:middle;margin-right:4px}
pre{background:#f6f6f6;padding:8px;overflow:auto;max-height:400px}
)";

// Marks the page as rendered and counts the plots: the render test reads the marker from the DOM.
constexpr std::string_view kScript = R"(
(function(){var n=document.querySelectorAll('svg.plot').length;var m=document.getElementById('render-check');
m.textContent='rendered '+n+' plots';document.documentElement.setAttribute('data-report','ready');})();
)";

std::string opt_s(const std::optional<double>& v, double minus = 0) {
    return v ? fmt::format("{:.2f}", *v - minus) : "-";
}

std::string badge(bool passed, std::string_view yes = "PASS", std::string_view no = "FAIL") {
    return fmt::format(R"(<span class="badge {}">{}</span>)", passed ? "pass" : "fail", passed ? yes : no);
}

std::string header(const RunData& run) {
    const std::string verdict = run.meta_or("verdict", "INCOMPLETE");
    bool budget = true;
    for (const auto& p : run.parameters) budget = budget && p.passed;
    std::string s = fmt::format(
        "<h1>hilgate run report: {}</h1>\n<p>Fault campaign: {} &nbsp; Error budget: {}</p>\n",
        escape(run.meta_or("bench", "?")),
        verdict == "INCOMPLETE" ? R"(<span class="badge warn">INCOMPLETE</span>)" : badge(verdict == "PASS"),
        badge(budget));
    s += fmt::format(
        "<p>hilgate {} &middot; configuration {} &middot; seed {} &middot; run time {:.1f} s{}{}</p>\n",
        escape(run.meta_or("hilgate_version", "?")), escape(run.meta_or("config_path", "?")),
        escape(run.meta_or("seed", "?")), run.t1_s,
        run.meta_or("interrupted", "0") == "1" ? " &middot; <b>stopped by signal</b>" : "",
        run.meta_or("complete", "0") == "1" ? ""
                                            : " &middot; <b>record incomplete (the run did not finish)</b>");
    const auto rec = run.counters.find("recorder");
    if (rec != run.counters.end()) {
        const auto get = [&](const char* k) { return rec->second.count(k) ? rec->second.at(k) : 0; };
        const bool lost = get("samples_dropped") || get("events_dropped") || get("write_errors");
        s += fmt::format(
            "<p{}>Recorder: {} samples written, {} dropped (queue full), {} events dropped, {} write "
            "errors</p>\n",
            lost ? R"( class="warn")" : "", get("samples_written"), get("samples_dropped"),
            get("events_dropped"), get("write_errors"));
    }
    return s;
}

std::string faults_table(const RunData& run) {
    std::string s = "<h2>Injected faults and detections</h2>\n";
    if (run.outcomes.empty()) return s + "<p>No fault was injected in this run.</p>\n";
    s += "<table><tr><th>fault</th><th>type</th><th>target</th><th>parameter</th><th>window "
         "(s)</th><th>detected (s)</th>"
         "<th>time to detect (s)</th><th>recovered (s)</th><th>reasons</th><th></th></tr>\n";
    for (const auto& o : run.outcomes)
        s += fmt::format(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.1f}-{}</td><td class=n>{}</td><td "
            "class=n>{}</td>"
            "<td class=n>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(o.name), escape(o.type), escape(o.target), escape(o.parameter), o.start_s,
            o.end_s ? fmt::format("{:.1f}", *o.end_s) : "end", opt_s(o.detected_s),
            opt_s(o.detected_s, o.start_s), opt_s(o.recovered_s), escape(o.reasons),
            badge(o.detected_s.has_value(), "DETECTED", "MISSED"));
    s += "</table>\n";
    s += fmt::format("<p>False alarms (FAILED with no fault to explain it): {}</p>\n",
                     run.false_alarms.size());
    if (run.false_alarms.empty()) return s;
    s += "<table><tr><th>parameter</th><th>t (s)</th><th>reasons</th></tr>\n";
    for (const auto& a : run.false_alarms)
        s += fmt::format("<tr><td>{}</td><td class=n>{:.2f}</td><td>{}</td></tr>\n", escape(a.from), a.t_s,
                         escape(a.reasons));
    return s + "</table>\n";
}

// The mean reference latitude of a position parameter (its own, or its sensor's latitude parameter's).
std::optional<double> mean_latitude(const RunData& run, const ParameterData& p) {
    const auto axis = validate::position_axis(p.info.model);
    if (axis == validate::PositionAxis::none) return std::nullopt;
    const std::string model = validate::latitude_model_of(p.info.model);
    for (const auto& q : run.parameters) {
        if (q.info.model != model) continue;
        double sum = 0;
        std::uint64_t n = 0;
        for (const auto& b : q.buckets)
            if (b.n) sum += 0.5 * (b.expected_min + b.expected_max), ++n;
        if (n) return sum / static_cast<double>(n);
    }
    return std::nullopt;
}

// RMS residual or sigma: metres on the ground for latitude and longitude, the parameter's unit otherwise.
std::string on_ground(const RunData& run, const ParameterData& p, double value) {
    const auto metres = validate::metres_text(validate::position_axis(p.info.model), mean_latitude(run, p), value, 0);
    return metres ? *metres : fmt::format("{:.4g}", value);
}

std::string budget_table(const RunData& run, const ReportOptions& o) {
    std::string s = fmt::format(
        "<h2>Error budget per sensor</h2>\n<p>A parameter passes when at least {:g} % of its samples "
        "outside fault windows lie within k&sigma; of the reference and RMS(residual/&sigma;) &le; {:g} "
        "(1 when the model's &sigma; is right). Gaussian: 68.3 / 95.4 / 99.7 % within 1 / 2 / 3 "
        "&sigma;.</p>\n",
        100 * o.min_within_k, o.max_nrms);
    s += "<table><tr><th>sensor</th><th>parameter</th><th>unit</th><th>samples</th><th>in "
         "budget</th><th>k</th><th>within k&sigma;</th>"
         "<th>1&sigma;</th><th>2&sigma;</th><th>3&sigma;</th><th>RMS r/&sigma;</th><th>mean "
         "r/&sigma;</th><th>RMS r</th>"
         "<th>RMS &sigma;</th><th>verdict</th></tr>\n";
    for (const auto& v : sensor_verdicts(run)) {
        for (const auto& p : run.parameters) {
            if (p.info.sensor != v.sensor) continue;
            const auto& st = p.stats;
            s += fmt::format(
                "<tr><td>{} {}</td><td>{}</td><td>{}</td><td class=n>{}</td><td class=n>{}</td><td "
                "class=n>{:g}</td>"
                "<td class=n>{:.2f} %</td><td class=n>{:.1f} %</td><td class=n>{:.1f} %</td><td "
                "class=n>{:.1f} %</td>"
                "<td class=n>{:.2f}</td><td class=n>{:+.2f}</td><td class=n>{}</td><td "
                "class=n>{}</td><td>{} {}</td></tr>\n",
                escape(v.sensor), badge(v.failed == 0), escape(p.info.name), escape(p.info.unit), st.samples,
                st.counted, p.info.gate_sigma, 100 * st.fraction(st.within_k), 100 * st.fraction(st.within_1),
                100 * st.fraction(st.within_2), 100 * st.fraction(st.within_3), st.nrms(), st.mean_z(),
                on_ground(run, p, st.rms_residual()), on_ground(run, p, st.rms_sigma()), badge(p.passed),
                escape(p.verdict_reason));
        }
    }
    return s + "</table>\n";
}

std::string counters_table(const RunData& run) {
    std::string s = "<h2>Bus and run counters</h2>\n";
    std::set<std::string> names;
    for (const auto& [scope, c] : run.counters)
        if (scope.rfind("bus:", 0) == 0)
            for (const auto& [n, v] : c) names.insert(n);
    if (!names.empty()) {
        s += "<table><tr><th>bus</th>";
        for (const auto& n : names) s += "<th>" + escape(n) + "</th>";
        s += "</tr>\n";
        for (const auto& [scope, c] : run.counters) {
            if (scope.rfind("bus:", 0) != 0) continue;
            s += "<tr><td>" + escape(scope.substr(4)) + "</td>";
            for (const auto& n : names)
                s += "<td class=n>" + (c.count(n) ? std::to_string(c.at(n)) : "-") + "</td>";
            s += "</tr>\n";
        }
        s += "</table>\n";
    }
    for (const char* scope : {"engine", "recorder"}) {
        const auto it = run.counters.find(scope);
        if (it == run.counters.end()) continue;
        s += fmt::format("<p><b>{}</b>:", scope);
        for (const auto& [n, v] : it->second) s += fmt::format(" {} {} &middot;", escape(n), v);
        s += "</p>\n";
    }
    return s;
}

std::string stimulus_section(const RunData& run) {
    if (run.stimuli.empty()) return "";
    std::string s =
        "<h2>Stimulus: commanded, applied and measured</h2>\n<p class=legend><span><i class=sw "
        "style=\"background:#777\"></i>commanded (the truth's set-point, after the device's limits)</span><span><i "
        "class=sw style=\"background:#1f5fa8\"></i>applied (the device's readback: the models' truth)</span><span><i "
        "class=sw style=\"background:#d2691e\"></i>measured by the sensor it feeds</span> (SI units)</p>\n";
    for (const auto& q : run.stimuli) {
        s += fmt::format("<h3>{}.{}</h3><p>{} readbacks, {} while not settled (their samples were not judged)"
                         "{}</p>\n",
                         escape(q.device), escape(q.quantity), q.readbacks, q.not_settled,
                         q.feeds.empty() ? "" : " &middot; feeds " + escape(fmt::format("{}", fmt::join(q.feeds, ", "))));
        s += stimulus_plot(run, q);
    }
    return s;
}

std::string parameter_section(const RunData& run, const ParameterData& p) {
    std::string s = fmt::format(R"(<section class="parameter" id="p-{}"><h3>{} {}</h3>)", p.info.idx,
                                escape(p.info.name), badge(p.passed));
    s += fmt::format(
        "<p>reference {} &middot; unit {} &middot; source {} {} {} &middot; {} samples{} &middot; {} health "
        "transitions</p>\n",
        escape(p.info.model), escape(p.info.unit.empty() ? "-" : p.info.unit), escape(p.info.source_kind),
        escape(p.info.source_bus), escape(p.info.source_label), p.stats.samples,
        p.sent_while_silent
            ? fmt::format(" &middot; {} values sent while the source was silent", p.sent_while_silent)
            : "",
        p.transitions.size());
    s += value_plot(run, p) + residual_plot(run, p) + health_strip(run, p);
    return s + "</section>\n";
}

constexpr std::string_view kLegend =
    R"(<p class="legend"><span><i class="sw" style="background:#d2691e"></i>measured</span><span><i class="sw" style="background:#1f5fa8"></i>reference</span>)"
    R"(<span><i class="sw" style="background:#9cc3ea"></i>&plusmn;k&sigma;</span><span><i class="sw" style="background:#6b3fa0"></i>residual</span>)"
    R"(<span><i class="sw" style="background:#f4c7c7"></i>fault window</span><span><i class="sw" style="background:#b00"></i>detection</span>)"
    R"(<span><i class="sw" style="background:#4caf50"></i>OK</span><span><i class="sw" style="background:#f0a020"></i>SUSPECT</span>)"
    R"(<span><i class="sw" style="background:#d32f2f"></i>FAILED</span> (each plot shows the min/max of the samples per pixel column; time in s)</p>)";

}  // namespace

std::string html_report(const RunData& run, const ReportOptions& options, std::string_view appendix) {
    std::string s =
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>hilgate report: " +
        escape(run.meta_or("bench", "?")) + "</title><style>" + std::string(kStyle) +
        "</style></head><body>\n";
    s += header(run) + faults_table(run) + budget_table(run, options) + counters_table(run) + stimulus_section(run);
    s += "<h2>Parameters</h2>\n" + std::string(kLegend) + "\n";
    for (const auto& p : run.parameters) s += parameter_section(run, p);
    s += appendix;
    s += "<h2>Configuration</h2>\n<details><summary>the configuration of this run</summary><pre>" +
         escape(run.config_text) + "</pre></details>\n";
    s += "<p id=\"render-check\">script did not run</p>\n<script>" + std::string(kScript) +
         "</script>\n</body></html>\n";
    return s;
}

}  // namespace hilgate::report
