#include "models/faults/fault.hpp"

#include <cmath>

#include "models/faults/bus_faults.hpp"

namespace hilgate::models {
namespace {
constexpr std::array<std::pair<std::string_view, FaultType>, 11> kTypes{{
    {"bias", FaultType::bias},
    {"drift", FaultType::drift},
    {"scale", FaultType::scale},
    {"noise", FaultType::noise},
    {"stuck", FaultType::stuck},
    {"dropout", FaultType::dropout},
    {"delay", FaultType::delay},
    {"spike", FaultType::spike},
    {"quantise", FaultType::quantise},
    {"intermittent", FaultType::intermittent},
    {"oscillation", FaultType::oscillation},
}};
}  // namespace

std::string_view to_string(FaultType t) {
    for (const auto& [s, v] : kTypes)
        if (v == t) return s;
    return "?";
}

bool parse_fault_type(std::string_view text, FaultType& out) {
    for (const auto& [s, v] : kTypes)
        if (s == text) {
            out = v;
            return true;
        }
    return false;
}

namespace {
constexpr std::string_view kBusFaultNames[] = {"ssm",        "parity",      "rate",
                                               "frame_drop", "frame_delay", "modbus_exception"};
}  // namespace

std::string_view bus_fault_name(const BusFaultKind& kind) { return kBusFaultNames[kind.index()]; }

std::vector<std::string_view> fault_type_names() {
    std::vector<std::string_view> names;
    for (const auto& [s, v] : kTypes) names.push_back(s);
    for (const auto s : kBusFaultNames) names.push_back(s);
    return names;
}

Fault::Fault(FaultSpec spec, std::size_t delay_capacity)
    : spec_(std::move(spec)), activation_(spec_.schedule, spec_.trigger) {
    if (spec_.type == FaultType::delay) history_.resize(std::max<std::size_t>(delay_capacity, 2));
}

std::optional<double> Fault::delayed(double t_s, double value) {
    // Record every sample (active or not) so the delay has history when it starts.
    if (size_ == history_.size()) {
        head_ = (head_ + 1) % history_.size();
        --size_;
        ++overflows_;
    }
    history_[(head_ + size_) % history_.size()] = {t_s, value};
    ++size_;
    if (!activation_.active(t_s)) return value;
    const double want = t_s - spec_.delay_s + 1e-9;  // sample times carry rounding: 1 ns tolerance
    std::optional<double> out;
    // Drop history older than the newest sample at or before `want`.
    while (size_ >= 2 && history_[(head_ + 1) % history_.size()][0] <= want) {
        head_ = (head_ + 1) % history_.size();
        --size_;
    }
    if (history_[head_][0] <= want) out = history_[head_][1];
    return out;
}

std::optional<double> Fault::apply(double t_s, double value, Rng& rng) {
    if (spec_.type == FaultType::delay) {
        auto out = delayed(t_s, value);
        if (!out) ++dropped_;
        return out;
    }
    const double age = activation_.window_age_s(t_s);
    const bool on = age >= 0.0;
    const bool started = on && !was_active_;
    was_active_ = on;
    if (spec_.type == FaultType::spike && !spec_.times_s.empty() && activation_.triggered()) {
        // Time-listed spikes: one sample at or after each listed time (relative to the trigger), window or
        // not.
        const double since = t_s - activation_.trigger_time_s();
        if (next_spike_ < spec_.times_s.size() && since >= spec_.times_s[next_spike_]) {
            while (next_spike_ < spec_.times_s.size() && since >= spec_.times_s[next_spike_]) ++next_spike_;
            return value + spec_.value;
        }
        return value;
    }
    if (!on) return value;
    const double k = activation_.intensity(t_s);
    switch (spec_.type) {
        case FaultType::bias:
            return value + k * spec_.value;
        case FaultType::drift:
            return value + k * spec_.rate_per_s * age;
        case FaultType::scale:
            return value * (1.0 + k * (spec_.value - 1.0));
        case FaultType::noise:
            return value + k * rng.normal(spec_.value);
        case FaultType::stuck:
            if (started) stuck_value_ = spec_.has_value ? spec_.value : value;
            return stuck_value_;
        case FaultType::dropout:
            ++dropped_;
            return std::nullopt;
        case FaultType::spike:
            return rng.uniform() < spec_.probability ? value + spec_.value : value;
        case FaultType::quantise:
            return spec_.value > 0.0 ? std::round(value / spec_.value) * spec_.value : value;
        case FaultType::intermittent: {
            const double cycle = spec_.on_s + spec_.off_s;
            if (cycle > 0.0 && std::fmod(age, cycle) >= spec_.on_s) {
                ++dropped_;
                return std::nullopt;
            }
            return value;
        }
        case FaultType::oscillation:
            return value + k * spec_.value *
                               std::sin(2.0 * 3.14159265358979323846 * spec_.frequency_hz * age +
                                        spec_.phase_deg * 3.14159265358979323846 / 180.0);
        case FaultType::delay:
            break;
    }
    return value;
}

std::optional<double> apply_faults(std::vector<Fault>& faults, double t_s, double value, Rng& rng) {
    std::optional<double> v = value;
    for (auto& f : faults) {
        if (!v) break;
        v = f.apply(t_s, *v, rng);
    }
    return v;
}

}  // namespace hilgate::models
