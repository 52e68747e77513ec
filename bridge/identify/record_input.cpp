#include "bridge/identify/record_input.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "bridge/config/bridge_config.hpp"
#include "bridge/record/sqlite_db.hpp"
#include "bridge/replay/recording.hpp"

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

// The readbacks of every stimulus quantity that was the truth, by bench quantity.
std::vector<BenchSeries> bench_readbacks(record::Database& db, const std::string& path) {
    const auto info = replay::read_info(db);
    const std::string source = info.config_path.empty() ? "<config recorded in " + path + ">" : info.config_path;
    const auto config = config::parse_bridge_config(toml::parse(info.config_text, std::string_view(source)), source);
    std::map<std::pair<std::string, std::string>, std::size_t> series_of;
    std::vector<BenchSeries> out;
    for (const auto& s : config.stimuli)
        for (const auto& q : s.quantities) {
            models::BenchQuantity truth{};
            if (!q.readback_is_truth || !models::parse_bench_quantity(q.setpoint, truth)) continue;
            series_of[{s.name, s.profile.quantities[q.profile_index].name}] = out.size();
            out.push_back({truth, {}, {}});
        }
    if (db.has_table("stimulus"))
        for (auto q = db.prepare("SELECT t_s, device, quantity, actual FROM stimulus WHERE kind = 'readback' AND "
                                 "actual IS NOT NULL ORDER BY t_s, rowid");
             q.step();)
            if (const auto it = series_of.find({q.text(1), q.text(2)}); it != series_of.end()) {
                out[it->second].t.push_back(q.real(0));
                out[it->second].value.push_back(q.real(3));
            }
    for (const auto& b : out)
        if (b.t.size() < 2)
            throw std::invalid_argument("record without truth: " + path +
                                        " ran on [[stimulus]] readbacks and keeps too few of them");
    return out;
}

// A readback series at t: linear between readbacks (heading across north the short way), held after the last.
std::optional<double> bench_at(const BenchSeries& b, double t) {
    if (t < b.t.front()) return std::nullopt;  // before the first readback the run used the commanded truth
    const auto hi = std::upper_bound(b.t.begin(), b.t.end(), t);
    if (hi == b.t.end()) return b.value.back();
    const std::size_t j = static_cast<std::size_t>(hi - b.t.begin());
    const double span = b.t[j] - b.t[j - 1];
    double change = b.value[j] - b.value[j - 1];
    if (b.quantity == models::BenchQuantity::heading_deg) change -= 360.0 * std::round(change / 360.0);
    return b.value[j - 1] + (span > 0 ? (t - b.t[j - 1]) / span : 0.0) * change;
}

}  // namespace

RecordSeries read_record(const std::string& path, const std::string& sensor, const std::string& output) {
    RecordSeries rec;
    try {
        record::Database db(path, record::Database::Mode::read_only);
        const toml::table root = toml::parse(config_text(db, path), path);
        rec.config = config::parse_model_config(root, path);
        if (root.contains("stimulus")) rec.bench = bench_readbacks(db, path);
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
    // The output's truth quantity, or the truth quantity of the output's own name (as a CSV's truth.<output>).
    const std::string_view key = spec.keys && !spec.keys->truth.empty() ? spec.keys->truth : spec.output;
    if (!models::truth_value(rec.truth->at(t.empty() ? 0.0 : t.front()), key))
        throw std::invalid_argument(
            fmt::format("record without truth for {}.{}: its truth is not a truth "
                        "quantity (export the record and give --truth-column)",
                        spec.sensor, spec.output));
    std::vector<double> u;
    u.reserve(t.size());
    std::vector<models::BenchValue> applied;
    for (double time : t) {
        models::TruthState state = rec.truth->at(time);
        applied.clear();
        for (const auto& b : rec.bench)
            if (const auto v = bench_at(b, time)) applied.push_back({b.quantity, *v});
        if (!applied.empty()) models::apply_bench_truth(state, applied);
        const auto v = models::truth_value(state, key);
        if (!v) throw std::invalid_argument("record without truth: no truth quantity " + std::string(key));
        u.push_back(*v);
    }
    return u;
}

}  // namespace hilgate::identify
