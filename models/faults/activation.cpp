#include "models/faults/activation.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace hilgate::models {
namespace {
constexpr std::array<std::pair<std::string_view, Compare>, 6> kCompares{{{"<", Compare::less},
                                                                         {"<=", Compare::less_equal},
                                                                         {">", Compare::greater},
                                                                         {">=", Compare::greater_equal},
                                                                         {"==", Compare::equal},
                                                                         {"!=", Compare::not_equal}}};
}

bool parse_compare(std::string_view text, Compare& out) {
    for (const auto& [s, c] : kCompares)
        if (s == text) {
            out = c;
            return true;
        }
    return false;
}

std::string_view to_string(Compare c) {
    for (const auto& [s, v] : kCompares)
        if (v == c) return s;
    return "?";
}

Activation::Activation(Schedule schedule, Trigger trigger)
    : schedule_(schedule), trigger_(std::move(trigger)), triggered_(trigger_.kind == Trigger::Kind::time) {}

void Activation::evaluate(double t_s, const ValueLookup& lookup) {
    if (triggered_ || trigger_.kind != Trigger::Kind::condition || !lookup) return;
    const auto v = lookup(trigger_.value_name);
    if (!v) return;
    bool hit = false;
    switch (trigger_.compare) {
        case Compare::less:
            hit = *v < trigger_.threshold;
            break;
        case Compare::less_equal:
            hit = *v <= trigger_.threshold;
            break;
        case Compare::greater:
            hit = *v > trigger_.threshold;
            break;
        case Compare::greater_equal:
            hit = *v >= trigger_.threshold;
            break;
        case Compare::equal:
            hit = *v == trigger_.threshold;
            break;
        case Compare::not_equal:
            hit = *v != trigger_.threshold;
            break;
    }
    if (hit) {
        triggered_ = true;
        trigger_t_ = t_s;
    }
}

void Activation::notify_event(std::string_view name, double t_s) {
    if (triggered_ || trigger_.kind != Trigger::Kind::event || name != trigger_.event) return;
    triggered_ = true;
    trigger_t_ = t_s;
}

double Activation::window_age_s(double t_s) const {
    if (!triggered_) return -1.0;
    double local = t_s - trigger_t_ - schedule_.start_s;
    if (local < 0.0) return -1.0;
    const double length = schedule_.end_s - schedule_.start_s;
    if (schedule_.repeat_s > 0.0) local = std::fmod(local, schedule_.repeat_s);
    return local < length ? local : -1.0;
}

bool Activation::active(double t_s) const {
    return window_age_s(t_s) >= 0.0;
}

double Activation::intensity(double t_s) const {
    const double age = window_age_s(t_s);
    if (age < 0.0) return 0.0;
    return schedule_.ramp_s > 0.0 ? std::min(1.0, age / schedule_.ramp_s) : 1.0;
}

}  // namespace hilgate::models
