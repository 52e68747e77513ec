#include "bridge/replay/replayer.hpp"

#include <cmath>
#include <limits>

#include "bridge/engine/model_setup.hpp"

namespace hilgate::replay {

Replayer::Replayer(const config::BridgeConfig& config, std::vector<engine::FaultWindow> windows)
    : config_(&config), streams_(config), windows_(std::move(windows)) {
    model_dt_s_ = 1.0 / config.bench.model_rate_hz;
    models_ = engine::build_models(config).models;  // the record's windows stand for the campaign
    const std::size_t n = config.parameters.size();
    links_.resize(n, {nullptr, 0});
    history_.resize(n);
    channels_.reserve(n);
    // The live run's allowance at the configured speed (a --speed given to that run is not in the record).
    const double latency_allowance_s = config.bench.latency_allowance_ms * 1e-3 * config.bench.speed;
    for (std::size_t i = 0; i < n; ++i) {
        const auto& p = config.parameters[i];
        if (!p.model.empty()) {
            links_[i] = models_.find(p.model);
            if (!links_[i].first)
                throw config::ConfigError(p.file, p.model_line,
                                          "no sensor output '" + p.model + "' (" + models_.known_outputs() + ")");
        }
        const auto& e = streams_.encoding(i);
        channels_.emplace_back(p, e.min_interval_s, e.max_interval_s, latency_allowance_s);
    }
    fault_active_.resize(windows_.size(), false);
    step_models(0.0);
}

engine::ReferenceValue Replayer::model_reference(std::size_t parameter) const {
    const auto [model, output] = links_[parameter];
    if (!model) return {0, std::numeric_limits<double>::infinity(), false};
    const auto r = model->reference(output);
    return {r.expected, r.sigma, model->available(output)};
}

void Replayer::step_models(double t_s) {
    const double dt = t_s - models_t_s_;
    models_.state = models_.truth->at(t_s);
    for (auto& s : models_.sensors) s.model->step(models_.state, dt);
    for (std::size_t i = 0; i < history_.size(); ++i) history_[i].push(t_s, model_reference(i));
    models_t_s_ = t_s;
    ++model_steps_;
}

// The engine's tick: whole model steps, then the channels' staleness check and the fault edges at that time.
void Replayer::step_to(double t_s) {
    while (models_t_s_ + model_dt_s_ <= t_s + 1e-9) {
        // Accumulated like the engine's steps, so the step times (and the references) are bit-identical.
        step_models(models_t_s_ + model_dt_s_);
        for (std::size_t i = 0; i < channels_.size(); ++i)
            channels_[i].on_tick(models_t_s_, history_[i].at(models_t_s_, config_->parameters[i].circular), events_,
                                 i);
        for (std::size_t w = 0; w < windows_.size(); ++w) {
            const bool active = models_t_s_ >= windows_[w].start_s && models_t_s_ < windows_[w].end_s;
            if (active == fault_active_[w]) continue;
            fault_active_[w] = active;
            for (auto* o : observers_) o->on_fault(windows_[w].name, windows_[w].target, active, models_t_s_);
        }
        report_events();
    }
}

void Replayer::feed(const RecordedSample& s) {
    if (s.parameter >= channels_.size()) {
        ++skipped_;
        return;
    }
    step_to(s.t_capture_s);
    const std::size_t i = s.parameter;
    const auto m = streams_.measurement(s);
    engine::Channel& c = channels_[i];
    const auto d = c.on_measurement(m, history_[i].at(m.t_s, config_->parameters[i].circular), events_, i);
    ++samples_;
    if (observers_.empty()) return;
    const auto& v = c.validator();
    const engine::SampleRecord r{i,    m.t_s,       s.t_publish_ns, m.raw,       m.value, c.last_expected(),
                                 c.last_sigma(), v.residual(), v.ratio(), v.health(), v.reasons(), d};
    for (auto* o : observers_) o->on_sample(r);
    report_events();
}

void Replayer::finish(double end_s) { step_to(end_s); }

void Replayer::report_events() {
    for (; events_reported_ < events_.size(); ++events_reported_)
        for (auto* o : observers_) o->on_health(events_[events_reported_]);
}

engine::Summary Replayer::summary() const {
    std::vector<std::string> models, names;
    for (const auto& p : config_->parameters) models.push_back(p.model), names.push_back(p.name);
    return engine::summarise(windows_, events_, models, names, models_t_s_, 10.0);
}

}  // namespace hilgate::replay
