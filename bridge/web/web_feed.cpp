#include "bridge/web/web_feed.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "bridge/record/fixed_text.hpp"

namespace hilgate::web {

namespace {

void number(std::string& out, double v, int digits = 7) {
    if (!std::isfinite(v)) out += "null";
    else fmt::format_to(std::back_inserter(out), "{:.{}g}", v, digits);
}

// Significant digits in a frame, what the page's table shows: values and references to 7 (latitudes and
// longitudes to 9: 1e-6 degrees, as ctl's table); sigma, residual and ratio to 5 (the table's 3 decimals
// below 100, 1 above), a position's to 7 (centimetres up to ~1 km).
constexpr int kValueDigits = 7, kPositionDigits = 9, kSpreadDigits = 5, kPositionSpreadDigits = 7;

}  // namespace

void WebFeed::on_sample(const engine::SampleRecord& s) {
    SampleSlot slot;
    slot.parameter = static_cast<std::uint32_t>(s.parameter);
    slot.health = static_cast<std::uint8_t>(s.health);
    slot.reasons = s.reasons;
    slot.t_s = s.t_capture_s;
    slot.measured = s.measured;
    slot.reference = s.expected;
    slot.sigma = s.sigma;
    slot.residual = s.residual;
    slot.ratio = s.ratio;
    if (!samples_.push(slot)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

void WebFeed::on_health(const engine::HealthEvent& e) {
    EdgeSlot slot;
    slot.kind = EdgeSlot::Kind::health;
    slot.parameter = static_cast<std::uint32_t>(e.parameter);
    slot.t_s = e.transition.t_s;
    slot.from = static_cast<std::uint8_t>(e.transition.from);
    slot.to = static_cast<std::uint8_t>(e.transition.to);
    slot.reasons = e.transition.reasons;
    if (!edges_.push(slot)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

void WebFeed::on_fault(std::string_view name, std::string_view target, bool active, double t_s) {
    EdgeSlot slot;
    slot.kind = EdgeSlot::Kind::fault;
    slot.active = active;
    slot.t_s = t_s;
    record::copy_fixed(slot.name, name);
    record::copy_fixed(slot.target, target);
    if (!edges_.push(slot)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

bool WebFeed::status(engine::ObserverStatus& out) const {
    out.name = "web";
    out.state = "serving";
    out.counters = {{"dropped", dropped()}, {"edges_not_kept", edges_not_kept_.load(std::memory_order_relaxed)}};
    return true;
}

StreamDecimator::StreamDecimator(std::size_t parameters) : latest_(parameters) {}

StreamDecimator::StreamDecimator(const std::vector<std::string>& models) : latest_(models.size()) {
    for (std::size_t i = 0; i < models.size(); ++i) {
        auto& l = latest_[i];
        l.axis = validate::position_axis(models[i]);
        if (l.axis == validate::PositionAxis::none) continue;
        // As ctl's status table: a latitude at its own reference, a longitude at its sensor's latitude's.
        const auto own = std::find(models.begin(), models.end(), validate::latitude_model_of(models[i]));
        l.latitude = l.axis == validate::PositionAxis::latitude ? i : static_cast<std::size_t>(own - models.begin());
    }
}

void StreamDecimator::absorb(const SampleSlot& s) {
    if (s.parameter >= latest_.size()) return;
    auto& l = latest_[s.parameter];
    l.worst = l.seen ? std::max(l.worst, s.health) : s.health;
    l.last = s;
    l.seen = true;
    t_s_ = std::max(t_s_, s.t_s);
    ++absorbed_;
}

void StreamDecimator::frame_json(std::string& out) {
    out.clear();
    out += "{\"t\":";
    number(out, t_s_);
    out += ",\"p\":[";
    for (std::size_t i = 0; i < latest_.size(); ++i) {
        auto& l = latest_[i];
        if (i) out += ',';
        if (!l.seen) {
            out += "null";
            continue;
        }
        const auto& s = l.last;
        out += '[';
        const bool position = l.axis != validate::PositionAxis::none;
        number(out, s.measured, position ? kPositionDigits : kValueDigits), out += ',';
        number(out, s.reference, position ? kPositionDigits : kValueDigits), out += ',';
        for (double v : {s.sigma, s.residual}) number(out, v, position ? kPositionSpreadDigits : kSpreadDigits), out += ',';
        number(out, s.ratio, kSpreadDigits), out += ',';
        fmt::format_to(std::back_inserter(out), "{},{}", l.worst, s.reasons);
        if (l.axis != validate::PositionAxis::none) {
            const bool known = l.latitude < latest_.size() && latest_[l.latitude].seen;
            out += ',';
            number(out,
                   known ? validate::metres_per_degree(l.axis, latest_[l.latitude].last.reference) : std::nan(""),
                   kValueDigits);
        }
        out += ']';
        l.worst = s.health;
    }
    out += "]}";
}

std::string edge_json(const EdgeSlot& e) {
    static constexpr const char* kHealth[] = {"OK", "SUSPECT", "FAILED"};
    nlohmann::ordered_json j{{"t", e.t_s}};
    if (e.kind == EdgeSlot::Kind::health) {
        j["kind"] = "health";
        j["p"] = e.parameter;
        j["from"] = kHealth[std::min<int>(e.from, 2)];
        j["to"] = kHealth[std::min<int>(e.to, 2)];
        j["reasons"] = e.reasons;
    } else {
        j["kind"] = "fault";
        j["name"] = e.name.data();
        j["target"] = e.target.data();
        j["active"] = e.active;
    }
    return j.dump();
}

}  // namespace hilgate::web
