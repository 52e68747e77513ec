#include <cstdio>
#include <map>

#include "bridge/campaign/campaign_outputs.hpp"
#include "bridge/report/svg_plot.hpp"

namespace hilgate::campaign {

namespace {

// XML 1.0 text allows no control characters but tab and newline; the rest is HTML's escaping.
std::string xml(std::string_view s) {
    std::string text;
    for (char ch : s)
        if (static_cast<unsigned char>(ch) >= 0x20 || ch == '\n' || ch == '\t') text += ch;
    return report::escape(text);
}

std::string seconds(double s) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3f", s);
    return text;
}

std::string at(const std::optional<double>& t) {
    return t ? seconds(*t) + " s" : "never";
}

std::string evidence(const CellRecord& cell, const RowResult& row) {
    const CellResult& r = cell.result;
    std::string out = "injected " + seconds(r.inject_s) + " s; applied on the bus " + at(r.applied_s) +
                      "; detected " + at(r.detected_s);
    if (r.ttd_s()) out += " (time to detect " + seconds(*r.ttd_s()) + " s)";
    if (!r.parameter.empty()) out += " by " + r.parameter;
    if (!r.reasons.empty()) out += ": " + r.reasons;
    out += "\nfalse alarms: " + std::to_string(r.false_alarms.size());
    for (const auto& f : r.false_alarms)
        out += "\n  " + f.parameter + " at " + seconds(f.t_s) + " s: " + f.reasons;
    out += "\nrun to " + seconds(r.end_s) + " s, " + std::to_string(r.samples) + " samples, " +
           std::to_string(r.model_steps) + " model steps, " + seconds(r.wall_s) + " s wall";
    out += "\nrow " + row.label + ": " + row.message;
    return out;
}

struct Counts {
    std::size_t tests = 0, failures = 0, errors = 0, skipped = 0;
    double time = 0;
    void add(Verdict v, double t) {
        ++tests, time += t;
        failures += v == Verdict::failure, errors += v == Verdict::error, skipped += v == Verdict::skipped;
    }
    std::string attributes() const {
        return " tests=\"" + std::to_string(tests) + "\" failures=\"" + std::to_string(failures) +
               "\" errors=\"" + std::to_string(errors) + "\" skipped=\"" + std::to_string(skipped) +
               "\" time=\"" + seconds(time) + "\"";
    }
};

std::string testcase(const std::string& classname, const std::string& name, double time, Verdict v,
                     const std::string& message, const std::string& out) {
    std::string s = "    <testcase classname=\"" + xml(classname) + "\" name=\"" + xml(name) + "\" time=\"" +
                    seconds(time) + "\">\n";
    if (v == Verdict::failure || v == Verdict::error) {
        const char* tag = v == Verdict::failure ? "failure" : "error";
        s += std::string("      <") + tag + " message=\"" + xml(message) + "\">" + xml(message) + "</" + tag +
             ">\n";
    } else if (v == Verdict::skipped) {
        s += "      <skipped message=\"" + xml(message) + "\"/>\n";
    }
    s += "      <system-out>" + xml(out) + "</system-out>\n    </testcase>\n";
    return s;
}

std::string search_case(const SearchResult& s, Counts& counts) {
    const auto& spec = *s.spec;
    const std::string name =
        "min_detectable " + (spec.row.magnitude_key == "rate_per_s" ? "rate" : spec.row.magnitude_key) +
        " within=" + number_text(spec.row.acceptance.max_ttd_s) + " start=" + number_text(spec.row.start_s);
    std::string out =
        s.message + "\ninterval [" + number_text(s.lower) + ", " + number_text(s.upper) + "]\nprobes:";
    for (const auto& p : s.probes) out += " " + number_text(p.magnitude) + ":" + number_text(p.p_detect);
    const Verdict v = s.min_detectable ? Verdict::pass : Verdict::failure;
    counts.add(v, 0);
    return testcase(s.classname, name, 0, v, s.message, out);
}

}  // namespace

std::string junit_xml(const CampaignConfig& c, const CampaignResult& r) {
    std::map<std::string, std::pair<Counts, std::string>> suites;  // by suite name, in name order
    Counts total;
    for (const auto& cell : r.cells) {
        auto& [counts, body] = suites[cell.suite];
        counts.add(cell.verdict, cell.result.wall_s);
        total.add(cell.verdict, cell.result.wall_s);
        body += testcase(cell.classname, cell.name, cell.result.wall_s, cell.verdict, cell.message,
                         evidence(cell, r.rows[cell.row]));
    }
    for (const auto& s : r.searches) {
        auto& [counts, body] = suites[s.suite];
        body += search_case(s, counts);
        total.add(s.min_detectable ? Verdict::pass : Verdict::failure, 0);
    }
    std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"" + xml(c.name) + "\"" +
                      total.attributes() + ">\n";
    for (const auto& [name, suite] : suites)
        out += "  <testsuite name=\"" + xml(name) + "\"" + suite.first.attributes() + ">\n" + suite.second +
               "  </testsuite>\n";
    return out + "</testsuites>\n";
}

}  // namespace hilgate::campaign
