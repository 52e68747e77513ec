#include "bridge/validate/validator.hpp"

#include <cmath>
#include <limits>

namespace hilgate::validate {

std::string_view to_string(Health h) {
    switch (h) {
        case Health::ok: return "OK";
        case Health::suspect: return "SUSPECT";
        case Health::failed: return "FAILED";
    }
    return "?";
}

std::string reasons_text(std::uint16_t reasons) {
    static constexpr std::pair<Reason, const char*> kNames[] = {
        {kResidual, "residual"}, {kStatus, "status"}, {kFailure, "failure"}, {kParity, "parity"},
        {kStale, "stale"},       {kFrozen, "frozen"}, {kNoReference, "no-reference"}, {kStimulus, "stimulus"}};
    std::string out;
    for (const auto& [bit, name] : kNames) {
        if (!(reasons & bit)) continue;
        if (!out.empty()) out += '+';
        out += name;
    }
    return out;
}

Validator::Validator(ValidationSettings settings, double min_interval_s, double max_interval_s,
                     double latency_allowance_s)
    : settings_(settings),
      min_interval_s_(min_interval_s),
      stale_after_s_(max_interval_s > 0 ? settings.stale_factor * max_interval_s + latency_allowance_s : 0) {}

std::optional<Transition> Validator::move_to(Health next, double t_s) {
    if (next == health_) return std::nullopt;
    const Transition t{t_s, health_, next, reasons_};
    health_ = next;
    if (next == Health::suspect) suspect_since_ = t_s;
    ++counters_.transitions;
    return t;
}

std::optional<Transition> Validator::observe(const Observation& o) {
    ++counters_.samples;
    if (start_t_ < 0) start_t_ = o.t_s;
    const double dt = has_sample_ ? o.t_s - last_t_ : 0.0;
    // 0.9: a transmitter within its tolerance jitters around the minimum interval
    if (has_sample_ && min_interval_s_ > 0 && dt < 0.9 * min_interval_s_) ++counters_.too_fast;
    has_sample_ = true;
    last_t_ = o.t_s;
    stale_ = false;

    std::uint16_t reasons = 0;
    if (!o.parity_ok) ++counters_.parity_errors, reasons |= kParity;
    if (!o.status_valid) ++counters_.status_invalid, reasons |= kStatus;
    if (o.failure_declared) reasons |= kFailure | kStatus;

    same_raw_ = (o.raw == last_raw_) ? same_raw_ + 1 : 1;
    last_raw_ = o.raw;
    if (settings_.frozen_samples > 0 && same_raw_ >= settings_.frozen_samples) reasons |= kFrozen;

    const bool value_usable = o.parity_ok && o.status_valid;
    if (value_usable) {
        residual_ = o.measured - o.expected;
        const double sigma = std::max(o.sigma, std::numeric_limits<double>::min());
        const double k = settings_.gate_sigma;
        ratio_ = residual_ * residual_ / (k * k * sigma * sigma);
        const double alpha = dt > 0 ? 1.0 - std::exp(-dt / settings_.ratio_tau_s) : 1.0;
        filtered_ += alpha * (std::min(ratio_, 1e6) - filtered_);
        if (ratio_ > 1.0) reasons |= kResidual;
    }
    const bool rejected = reasons != 0;
    if (rejected) ++counters_.rejected, last_rejected_ = o.t_s;
    reasons_ = reasons | (health_ == Health::ok ? 0 : (reasons_ & ~(kStale | kStimulus)));
    if (!rejected && health_ == Health::ok) reasons_ = 0;

    if (reasons & kFailure) return move_to(Health::failed, o.t_s);
    switch (health_) {
        case Health::ok:
            if (rejected) return move_to(Health::suspect, o.t_s);
            break;
        case Health::suspect:
            if ((rejected && o.t_s - suspect_since_ >= settings_.confirm_s) || filtered_ > 1.0)
                return move_to(Health::failed, o.t_s);
            if (!rejected && o.t_s - last_rejected_ >= settings_.confirm_s && filtered_ < 0.5) {
                reasons_ = 0;
                return move_to(Health::ok, o.t_s);
            }
            break;
        case Health::failed:
            if (!rejected && o.t_s - last_rejected_ >= settings_.recover_s && filtered_ < 0.5) {
                reasons_ = 0;
                return move_to(Health::ok, o.t_s);
            }
            break;
    }
    return std::nullopt;
}

void Validator::pause(double t_s) {
    ++counters_.paused;
    if (start_t_ < 0) start_t_ = t_s;
    has_sample_ = true;
    last_t_ = t_s;
    stale_ = false;
    reasons_ = (reasons_ & ~kStale) | kStimulus;
}

std::optional<Transition> Validator::tick(double t_s) {
    if (stale_after_s_ <= 0 || stale_) return std::nullopt;
    if (start_t_ < 0) start_t_ = t_s;  // staleness of a stream that never started counts from the first tick
    const double since = has_sample_ ? last_t_ : start_t_;
    if (t_s - since <= stale_after_s_) return std::nullopt;
    stale_ = true;
    ++counters_.stale_events;
    reasons_ |= kStale;
    last_rejected_ = t_s;
    return move_to(Health::failed, t_s);
}

void BiasEstimator::learn(double residual, double ratio, Health health, double dt_s) {
    if (health != Health::ok || ratio > settings_.bias_max_ratio || !std::isfinite(residual)) return;
    // A running mean at first, then an exponential window of bias_tau_s.
    ++learned_;
    const double alpha = std::max(1.0 / static_cast<double>(learned_),
                                  1.0 - std::exp(-std::max(dt_s, 0.0) / settings_.bias_tau_s));
    bias_ += alpha * (residual - bias_);
}

}  // namespace hilgate::validate
