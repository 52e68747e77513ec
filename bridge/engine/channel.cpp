#include "bridge/engine/channel.hpp"

#include <cmath>

namespace hilgate::engine {

namespace {
PublishStatus failed_status(config::FailedStatus s) {
    switch (s) {
        case config::FailedStatus::ncd: return PublishStatus::ncd;
        case config::FailedStatus::failure_warning: return PublishStatus::failure_warning;
        case config::FailedStatus::test: return PublishStatus::test;
        case config::FailedStatus::normal: return PublishStatus::normal;
    }
    return PublishStatus::ncd;
}
}  // namespace

Channel::Channel(const config::ParameterConfig& config, double min_interval_s, double max_interval_s,
                 double latency_allowance_s)
    : config_(&config),
      validator_(config.validation, min_interval_s, max_interval_s, latency_allowance_s),
      bias_(config.correction),
      min_interval_s_(min_interval_s),
      max_interval_s_(max_interval_s) {}

double Channel::wrap(double residual) const {
    if (!config_->circular) return residual;
    return residual - 360.0 * std::floor((residual + 180.0) / 360.0);
}

Decision Channel::on_measurement(const Measurement& m, const ReferenceValue& ref, std::vector<HealthEvent>& events,
                                 std::size_t index) {
    const double dt = m.t_s - last_t_;
    last_t_ = m.t_s;
    last_measured_ = m.value;
    last_expected_ = ref.expected;
    last_sigma_ = std::sqrt(ref.sigma * ref.sigma + m.quantum * m.quantum / 12.0);
    validate::Observation o;
    o.t_s = m.t_s;
    // The wrapped residual is what the validator sees for angles: compare as measured = expected + residual.
    o.expected = ref.expected;
    o.measured = ref.expected + wrap(m.value - ref.expected);
    o.sigma = last_sigma_;
    o.status_valid = m.status_valid && ref.available;
    o.failure_declared = m.failure_declared;
    o.parity_ok = m.parity_ok;
    o.raw = m.raw;
    if (ref.paused) {
        validator_.pause(m.t_s);
    } else {
        if (auto t = validator_.observe(o)) events.push_back({index, *t});
        if (o.status_valid && o.parity_ok)
            bias_.learn(validator_.residual(), validator_.ratio(), validator_.health(), dt);
    }
    last_decision_ = decide(m.value, ref, m.t_s);
    return last_decision_;
}

Decision Channel::decide(double measured, const ReferenceValue& ref, double t_s) {
    Decision d;
    if (validator_.health() != validate::Health::failed || config_->on_failed == config::OnFailed::pass) {
        d.value = bias_.corrected(measured);
        return d;
    }
    d.status = failed_status(config_->failed_status);
    if (config_->on_failed == config::OnFailed::substitute && (ref.fused || ref.available)) {
        d.value = ref.fused.value_or(ref.expected);
        d.substituted = true;
        d.fused = ref.fused.has_value();
        ++substituted_;
        fused_ += d.fused;
        last_substitute_t_ = t_s;
    } else {
        d.value = last_decision_.value;  // hold the last good value, flagged
    }
    return d;
}

std::optional<Decision> Channel::on_tick(double t_s, const ReferenceValue& ref, std::vector<HealthEvent>& events,
                                         std::size_t index) {
    if (auto t = validator_.tick(t_s)) events.push_back({index, *t});
    if (!(validator_.reasons() & validate::kStale)) return std::nullopt;
    // The sensor went quiet: keep the system under test fed at the stream's nominal interval.
    const double interval = max_interval_s_ > 0 ? 0.5 * (min_interval_s_ + max_interval_s_) : 0.1;
    if (t_s - last_substitute_t_ < interval) return std::nullopt;
    const bool heard = validator_.counters().samples > 0;
    if (!heard && validator_.health() != validate::Health::failed) return std::nullopt;  // nothing to hold yet
    last_expected_ = ref.expected;
    last_decision_ = decide(last_measured_, ref, t_s);
    // A silent source has no computed data: a held or passed value goes out flagged, never as fresh data.
    if (!last_decision_.substituted && last_decision_.status == PublishStatus::normal)
        last_decision_.status = PublishStatus::ncd;
    last_substitute_t_ = t_s;
    return last_decision_;
}

}  // namespace hilgate::engine
