#include "bridge/identify/record_input.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "bridge/record/sqlite_db.hpp"

namespace hilgate::identify {
namespace {

// Linear interpolation onto t0 + k ts, ts the median interval: a bus delivers samples with jitter.
RecordColumns resample(const RecordColumns& raw) {
    RecordColumns out;
    if (raw.t.size() < 2) return raw;
    std::vector<double> dt;
    for (std::size_t k = 1; k < raw.t.size(); ++k) dt.push_back(raw.t[k] - raw.t[k - 1]);
    std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
    const double ts = dt[dt.size() / 2];
    if (!(ts > 0)) throw std::invalid_argument("the record's samples have no time step");
    std::size_t j = 0;
    for (double t = raw.t.front(); t <= raw.t.back();
         t = raw.t.front() + static_cast<double>(out.t.size()) * ts) {
        while (j + 2 < raw.t.size() && raw.t[j + 1] < t) ++j;
        const double span = raw.t[j + 1] - raw.t[j];
        const double f = span > 0 ? std::clamp((t - raw.t[j]) / span, 0.0, 1.0) : 0.0;
        out.t.push_back(t);
        out.y.push_back(raw.y[j] + f * (raw.y[j + 1] - raw.y[j]));
    }
    return out;
}

std::string config_text(record::Database& db, const std::string& path) {
    std::string text;
    if (db.has_table("config"))
        for (auto q = db.prepare("SELECT text FROM config LIMIT 1"); q.step();) text = q.text(0);
    if (text.empty())
        throw std::invalid_argument("record without truth: " + path +
                                    " keeps no configuration to rebuild it from");
    return text;
}

}  // namespace

RecordSeries read_record(const std::string& path, const std::string& sensor, const std::string& output) {
    RecordSeries rec;
    try {
        record::Database db(path, record::Database::Mode::read_only);
        const toml::table root = toml::parse(config_text(db, path), path);
        if (root.contains("stimulus"))
            throw std::invalid_argument("record without truth: " + path +
                                        " ran on [[stimulus]] readbacks, which the record does not keep");
        rec.config = config::parse_model_config(root, path);
        auto params = db.prepare("SELECT idx, model FROM parameters WHERE sensor = ? ORDER BY idx");
        params.bind(1, std::string_view(sensor));
        const std::string sql = fmt::format(
            "SELECT t_capture_s, measured FROM samples WHERE parameter = ? AND measured IS NOT NULL AND {} "
            "ORDER BY t_capture_s",
            record::measured_samples(db));
        while (params.step()) {
            const std::string model = params.text(1);
            const std::string name = model.substr(model.find('.') + 1);
            if (!output.empty() && name != output) continue;
            RecordColumns raw;
            auto q = db.prepare(sql);
            q.bind(1, params.integer(0));
            while (q.step()) raw.t.push_back(q.real(0)), raw.y.push_back(q.real(1));
            rec.outputs[name] = resample(raw);
        }
    } catch (const record::RecordError& e) {
        throw std::invalid_argument(e.what());
    } catch (const toml::parse_error& e) {
        throw std::invalid_argument(
            fmt::format("record without truth: its configuration does not parse ({})", e.description()));
    }
    if (rec.outputs.empty())
        throw std::invalid_argument(fmt::format("{} has no samples of sensor '{}'{}", path, sensor,
                                                output.empty() ? "" : " output '" + output + "'"));
    try {
        rec.truth = config::build_truth(rec.config.truth);
    } catch (const std::exception& e) {
        throw std::invalid_argument(std::string("record without truth: ") + e.what());
    }
    return rec;
}

std::vector<double> rec_truth(RecordSeries& rec, const ChannelSpec& spec, const std::vector<double>& t) {
    if (!spec.keys || spec.keys->truth.empty())
        throw std::invalid_argument(
            fmt::format("record without truth for {}.{}: its truth is not a truth "
                        "quantity (export the record and give --truth-column)",
                        spec.sensor, spec.output));
    std::vector<double> u;
    u.reserve(t.size());
    for (double time : t) {
        const auto v = models::truth_value(rec.truth->at(time), spec.keys->truth);
        if (!v)
            throw std::invalid_argument("record without truth: no truth quantity " +
                                        std::string(spec.keys->truth));
        u.push_back(*v);
    }
    return u;
}

}  // namespace hilgate::identify
