#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "bridge/campaign/campaign_outputs.hpp"
#include "bridge/report/svg_plot.hpp"

namespace hilgate::campaign {

namespace {

using report::escape;

// Red at P_D 0 through yellow to green at 1.
std::string colour(double p) {
    char text[32];
    const int r = p < 0.5 ? 220 : static_cast<int>(220 - (p - 0.5) * 2 * 170);
    const int g = p < 0.5 ? static_cast<int>(60 + p * 2 * 150) : 190;
    std::snprintf(text, sizeof text, "rgb(%d,%d,70)", r, g);
    return text;
}

std::string num(const std::optional<double>& v) {
    if (!v) return "-";
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", *v);
    return text;
}

struct Cell {
    std::size_t run = 0, detected = 0, false_alarms = 0;
    std::vector<double> ttd;
    std::vector<std::string> rows;  // per row: label, P_D
};

std::string matrix_table(const CampaignResult& r) {
    std::set<std::string> types, targets;
    std::map<std::pair<std::string, std::string>, Cell> cells;  // (target, type)
    for (const auto& row : r.rows) {
        types.insert(row.spec->type), targets.insert(row.suite);
        Cell& c = cells[{row.suite, row.spec->type}];
        c.run += row.run, c.detected += row.detected, c.false_alarms += row.with_false_alarms;
        c.ttd.insert(c.ttd.end(), row.ttd_s.begin(), row.ttd_s.end());
        c.rows.push_back(row.label + ": P_D " + num(row.p_detect) + (row.passed ? "" : " FAIL"));
    }
    std::string out = "<table><tr><th>target \\ fault</th>";
    for (const auto& t : types) out += "<th>" + escape(t) + "</th>";
    out += "</tr>\n";
    for (const auto& target : targets) {
        out += "<tr><th>" + escape(target) + "</th>";
        for (const auto& type : types) {
            auto it = cells.find({target, type});
            if (it == cells.end()) {
                out += "<td class=\"none\">not covered</td>";
                continue;
            }
            Cell& c = it->second;
            std::sort(c.ttd.begin(), c.ttd.end());
            const double p = c.run ? static_cast<double>(c.detected) / static_cast<double>(c.run) : 0;
            const auto median = c.ttd.empty() ? std::nullopt : std::optional<double>(c.ttd[c.ttd.size() / 2]);
            const auto max = c.ttd.empty() ? std::nullopt : std::optional<double>(c.ttd.back());
            std::string title;
            for (const auto& line : c.rows) title += line + "\n";
            out += "<td style=\"background:" + colour(p) + "\" title=\"" + escape(title) + "\"><b>P_D " +
                   num(p) + "</b><br>TTD median " + num(median) + " s, max " + num(max) +
                   " s<br>false alarms " + std::to_string(c.false_alarms) + " of " + std::to_string(c.run) +
                   "</td>";
        }
        out += "</tr>\n";
    }
    return out + "</table>\n";
}

std::string search_table(const CampaignResult& r) {
    if (r.searches.empty()) return "";
    std::string out =
        "<h2>Minimum detectable fault</h2>\n<table><tr><th>target</th><th>fault</th><th>within</th>"
        "<th>P_D required</th><th>minimum detectable</th><th>interval</th><th></th></tr>\n";
    for (const auto& s : r.searches) {
        const auto& row = s.spec->row;
        out += "<tr><td>" + escape(s.suite) + "</td><td>" + escape(row.type) + " (" +
               escape(row.magnitude_key) + ")</td><td>" + num(row.acceptance.max_ttd_s) + " s</td><td>" +
               num(row.acceptance.p_detect) + "</td><td>" + num(s.min_detectable) + "</td><td>[" +
               num(s.lower) + ", " + num(s.upper) + "]</td><td>" + escape(s.message) + "</td></tr>\n";
    }
    return out + "</table>\n";
}

}  // namespace

std::string coverage_html(const CampaignConfig& c, const CampaignResult& r) {
    std::size_t passed = 0;
    for (const auto& row : r.rows) passed += row.passed;
    return "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + escape(c.name) +
           "</title><style>body{font-family:sans-serif}table{border-collapse:collapse}td,th{border:1px solid "
           "#999;padding:6px;text-align:center}td.none{background:#eee;color:#777}</style></"
           "head><body>\n<h1>" +
           escape(c.name) + "</h1>\n<p>bench " + escape(c.bench.bench.name) + ", " +
           std::to_string(c.seeds.size()) + " seeds, " + std::to_string(r.cells.size()) + " cells, " +
           std::to_string(passed) + " of " + std::to_string(r.rows.size()) + " rows pass their acceptance" +
           (r.interrupted ? " (interrupted)" : "") +
           ". Colour: probability of detection within the row's time to detect.</p>\n" + matrix_table(r) +
           search_table(r) + "</body></html>\n";
}

}  // namespace hilgate::campaign
