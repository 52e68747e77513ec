#include "bridge/identify/input.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "bridge/config/model_config.hpp"
#include "bridge/config/toml_reader.hpp"
#include "bridge/identify/record_input.hpp"
#include "models/truth/atmosphere.hpp"

namespace hilgate::identify {
namespace {

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::size_t start = 0;
    for (;;) {
        const std::size_t comma = line.find(',', start);
        std::string cell = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
        while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
        out.push_back(std::move(cell));
        if (comma == std::string::npos) return out;
        start = comma + 1;
    }
}

struct Csv {
    std::vector<std::string> header;
    std::vector<std::vector<double>> columns;  // NaN for an empty cell (an unavailable output)
};

Csv read_csv(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::invalid_argument("cannot read '" + path + "'");
    Csv csv;
    std::string line;
    if (!std::getline(in, line)) throw std::invalid_argument(path + ": empty file");
    csv.header = split(line);
    csv.columns.resize(csv.header.size());
    for (std::size_t row = 2; std::getline(in, line); ++row) {
        if (line.empty() || line == "\r") continue;
        const auto cells = split(line);
        if (cells.size() != csv.header.size())
            throw std::invalid_argument(fmt::format("{}:{}: {} cells, the header has {}", path, row,
                                                    cells.size(), csv.header.size()));
        for (std::size_t c = 0; c < cells.size(); ++c) {
            double v = std::nan("");
            if (!cells[c].empty()) {
                const auto r = std::from_chars(cells[c].data(), cells[c].data() + cells[c].size(), v);
                if (r.ec != std::errc() || r.ptr != cells[c].data() + cells[c].size() || !std::isfinite(v))
                    throw std::invalid_argument(
                        fmt::format("{}:{}: column '{}' holds '{}', not a finite number", path, row,
                                    csv.header[c], cells[c]));
            }
            csv.columns[c].push_back(v);
        }
    }
    return csv;
}

std::size_t column(const Csv& csv, const std::string& name) {
    const auto it = std::find(csv.header.begin(), csv.header.end(), name);
    return it == csv.header.end() ? csv.header.size() : static_cast<std::size_t>(it - csv.header.begin());
}

// The longest run of rows where both the output and its truth are present, evenly spaced.
Series series_from(const std::vector<double>& t, const std::vector<double>& y, const std::vector<double>& u,
                   const std::string& what, std::vector<std::string>& warnings) {
    std::size_t best_from = 0, best_len = 0, from = 0;
    for (std::size_t k = 0; k <= y.size(); ++k) {
        const bool ok = k < y.size() && !std::isnan(y[k]) && !std::isnan(u[k]) && !std::isnan(t[k]);
        if (ok) continue;
        if (k - from > best_len) best_from = from, best_len = k - from;
        from = k + 1;
    }
    if (best_len < y.size())
        warnings.push_back(fmt::format("{}: {} of {} rows used (the longest run without empty cells)", what,
                                       best_len, y.size()));
    Series s;
    s.y.assign(y.begin() + best_from, y.begin() + best_from + best_len);
    s.truth.assign(u.begin() + best_from, u.begin() + best_from + best_len);
    if (best_len >= 2) {
        s.ts = (t[best_from + best_len - 1] - t[best_from]) / static_cast<double>(best_len - 1);
        for (std::size_t k = best_from + 1; k < best_from + best_len; ++k)
            if (std::abs(t[k] - t[k - 1] - s.ts) > 1e-6 * s.ts + 1e-9)
                throw std::invalid_argument(
                    fmt::format("{}: rows are not evenly spaced in t_s (at t = {:g} s)", what, t[k]));
    }
    return s;
}

void apply_sensor_config(const config::ModelConfig& cfg, const std::string& sensor, LoadedInput& out,
                         const std::string& where) {
    const auto* s = cfg.find_sensor(sensor);
    if (!s) throw std::invalid_argument(fmt::format("{} has no [[sensor]] named '{}'", where, sensor));
    out.type = s->type;
    out.given = s->params;
}

ChannelSpec spec_for(const InputOptions& o, const LoadedInput& in, const std::string& output) {
    ChannelSpec spec;
    spec.sensor = o.sensor;
    spec.output = output;
    spec.type = in.type;
    spec.keys = find_channel_keys(in.type, output);
    spec.order = o.order;
    spec.raw = o.raw;
    if (const auto* info = models::find_sensor_type(in.type))
        spec.configured = models::resolve_params(*info, in.given);
    const auto dot = output.rfind('_');
    spec.unit = dot == std::string::npos ? "" : output.substr(dot + 1);
    if (spec.unit == "mps") spec.unit = "m/s";
    return spec;
}

// The barometric altimeter measures from the pressure set on it, not from the standard datum.
double truth_offset(const ChannelSpec& spec) {
    if (spec.type != "baro_altimeter" || !spec.configured) return 0;
    return models::isa::pressure_altitude_m(spec.configured->at("reference_pressure_pa"));
}

std::string truth_column_for(const Csv& csv, const InputOptions& o, const ChannelSpec& spec) {
    if (!o.truth_column.empty()) return o.truth_column;
    if (spec.keys && !spec.keys->truth.empty()) return "truth." + std::string(spec.keys->truth);
    if (column(csv, "truth." + spec.output) < csv.header.size()) return "truth." + spec.output;
    if (column(csv, "truth") < csv.header.size()) return "truth";
    throw std::invalid_argument(
        fmt::format("no truth for {}.{} in {}: give --truth-column (or --config / --type "
                    "for a sensor whose truth identify knows)",
                    spec.sensor, spec.output, o.path));
}

void load_csv(const InputOptions& o, LoadedInput& out) {
    const Csv csv = read_csv(o.path);
    const std::size_t t_col = column(csv, "t_s");
    if (t_col == csv.header.size()) throw std::invalid_argument(o.path + ": no t_s column");
    std::vector<std::string> outputs;
    const std::string prefix = o.sensor + ".";
    for (const auto& h : csv.header)
        if (h.starts_with(prefix) && !h.ends_with(".expected") && !h.ends_with(".sigma"))
            outputs.push_back(h.substr(prefix.size()));
    const bool plain = outputs.empty();
    if (plain) outputs.push_back(o.column.empty() ? "value" : o.column);
    if (!o.output.empty()) {
        if (std::find(outputs.begin(), outputs.end(), o.output) == outputs.end())
            throw std::invalid_argument(
                fmt::format("{} has no column {}{}", o.path, plain ? "" : prefix, o.output));
        outputs = {o.output};
    }
    for (const auto& output : outputs) {
        Channel ch{spec_for(o, out, output), {}};
        const std::string y_name = plain ? output : !o.column.empty() ? o.column : prefix + output;
        const std::size_t y_col = column(csv, y_name);
        if (y_col == csv.header.size())
            throw std::invalid_argument(fmt::format("{} has no column '{}'", o.path, y_name));
        const std::string truth_name = truth_column_for(csv, o, ch.spec);
        const std::size_t u_col = column(csv, truth_name);
        if (u_col == csv.header.size())
            throw std::invalid_argument(fmt::format("{} has no truth column '{}'", o.path, truth_name));
        std::vector<double> u = csv.columns[u_col];
        const double offset = truth_offset(ch.spec);
        for (double& v : u) v -= offset;
        ch.series =
            series_from(csv.columns[t_col], csv.columns[y_col], u, o.sensor + "." + output, out.warnings);
        out.channels.push_back(std::move(ch));
    }
}

}  // namespace

LoadedInput load_input(const InputOptions& o) {
    LoadedInput out;
    out.type = o.type;
    if (!o.config.empty()) {
        const auto root = config::load_with_includes(o.config);
        apply_sensor_config(config::parse_model_config(root, o.config), o.sensor, out, o.config);
    }
    if (o.path.ends_with(".db")) {
        RecordSeries rec = read_record(o.path, o.sensor, o.output);
        if (o.config.empty()) apply_sensor_config(rec.config, o.sensor, out, o.path);
        for (auto& [output, columns] : rec.outputs) {
            Channel ch{spec_for(o, out, output), {}};
            std::vector<double> u;
            try {
                u = rec_truth(rec, ch.spec, columns.t);
            } catch (const std::invalid_argument& e) {
                if (!o.output.empty()) throw;  // the one output asked for
                out.warnings.push_back(std::string(e.what()) + ": skipped");
                continue;
            }
            const double offset = truth_offset(ch.spec);
            for (double& v : u) v -= offset;
            ch.series = series_from(columns.t, columns.y, u, o.sensor + "." + output, out.warnings);
            out.channels.push_back(std::move(ch));
        }
        if (out.channels.empty())
            throw std::invalid_argument(fmt::format("record without truth for any output of {}: {}", o.sensor,
                                                    out.warnings.empty() ? "" : out.warnings.front()));
        return out;
    }
    load_csv(o, out);
    return out;
}

}  // namespace hilgate::identify
