#include "bridge/replay/replayer.hpp"

#include <cmath>
#include <limits>

#include "bridge/engine/model_setup.hpp"

namespace hilgate::replay {

Replayer::Replayer(const config::BridgeConfig& config, std::vector<engine::FaultWindow> windows)
    : config_(&config),
      // the record's windows stand for the campaign
      refs_(engine::build_models(config).models, config),
      streams_(config),
      windows_(std::move(windows)) {
    model_dt_s_ = 1.0 / config.bench.model_rate_hz;
    const std::size_t n = config.parameters.size();
    channels_.reserve(n);
    // The live run's allowance at the configured speed (a --speed given to that run is not in the record).
    const double latency_allowance_s = config.bench.latency_allowance_ms * 1e-3 * config.bench.speed;
    for (std::size_t i = 0; i < n; ++i) {
        const auto& p = config.parameters[i];
        const auto& e = streams_.encoding(i);
        channels_.emplace_back(p, e.min_interval_s, e.max_interval_s, latency_allowance_s);
    }
    fault_active_.resize(windows_.size(), false);
}

// The engine's tick: whole model steps, then the channels' staleness check and the fault edges at that time.
void Replayer::step_to(double t_s) {
    while (refs_.t_s() + model_dt_s_ <= t_s + 1e-9) {
        // Accumulated like the engine's steps, so the step times (and the references) are bit-identical.
        stimulus_.advance(refs_.t_s() + model_dt_s_, refs_);
        refs_.step(refs_.t_s() + model_dt_s_);
        const double now = refs_.t_s();
        for (std::size_t i = 0; i < channels_.size(); ++i) {
            const auto d = channels_[i].on_tick(now, refs_.at(i, now), events_, i);
            if (!d) continue;
            // The publish time of a replayed tick is not the live one's; the recorded row's is not known
            // here.
            const engine::SampleRecord r = engine::silent_sample(channels_[i], i, now, 0, *d);
            for (auto* o : observers_) o->on_sample(r);
        }
        for (std::size_t w = 0; w < windows_.size(); ++w) {
            const bool active = now >= windows_[w].start_s && now < windows_[w].end_s;
            if (active == fault_active_[w]) continue;
            fault_active_[w] = active;
            for (auto* o : observers_) o->on_fault(windows_[w].name, windows_[w].target, active, now);
        }
        report_events();
    }
}

void Replayer::feed(const RecordedSample& s) {
    if (s.parameter >= channels_.size()) {
        ++skipped_;
        return;
    }
    // To the model step the live run had reached: a polled value captured before a tick but handed over after
    // it was decided after that tick, against the reference interpolated between the two steps.
    step_to(std::max(s.t_capture_s, s.t_decided_s));
    const std::size_t i = s.parameter;
    const auto m = streams_.measurement(s);
    engine::Channel& c = channels_[i];
    stimulus_.advance(m.t_s, refs_);
    engine::ReferenceValue ref = refs_.at(i, m.t_s);
    ref.paused = stimulus_.gated(i);
    const auto d = c.on_measurement(m, ref, events_, i);
    refs_.observe(i, m, c);
    ++samples_;
    if (observers_.empty()) return;
    const engine::SampleRecord r = engine::measured_sample(c, i, m, refs_.t_s(), s.t_publish_ns, d);
    for (auto* o : observers_) o->on_sample(r);
    report_events();
}

void Replayer::finish(double end_s) {
    step_to(end_s);
}

void Replayer::report_events() {
    for (; events_reported_ < events_.size(); ++events_reported_)
        for (auto* o : observers_) o->on_health(events_[events_reported_]);
}

engine::Summary Replayer::summary() const {
    return engine::summarise(windows_, events_, config_->parameters, refs_.t_s());
}

}  // namespace hilgate::replay
