#include "bridge/stimulus/settle.hpp"

#include <cmath>

namespace hilgate::stimulus {

const char* to_string(SettleState s) {
    switch (s) {
        case SettleState::settled: return "settled";
        case SettleState::moving: return "moving";
        case SettleState::timed_out: return "not settling";
    }
    return "?";
}

SettleState SettleTracker::update(double t_s, double commanded, double actual, std::optional<bool> device_says) {
    const bool in = device_says.value_or(std::abs(actual - commanded) <= settings_.tolerance);
    if (!in) in_since_ = -1;
    else if (in_since_ < 0) in_since_ = t_s;
    if (in && t_s - in_since_ >= settings_.dwell_s) {
        state_ = SettleState::settled;
        unsettled_since_ = -1;
        return state_;
    }
    if (unsettled_since_ < 0) unsettled_since_ = t_s;
    if (t_s - unsettled_since_ > settings_.max_wait_s) {
        if (state_ != SettleState::timed_out) ++timeouts_;
        state_ = SettleState::timed_out;
    } else if (state_ != SettleState::timed_out) {
        state_ = SettleState::moving;
    }
    return state_;
}

}  // namespace hilgate::stimulus
