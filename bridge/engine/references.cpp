#include "bridge/engine/references.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "bridge/config/config_error.hpp"

namespace hilgate::engine {

References::References(ModelSet models, const config::BridgeConfig& config)
    : config_(&config), models_(std::move(models)), fusions_(config.fusions, config.parameters.size()) {
    const std::size_t n = config.parameters.size();
    links_.resize(n);
    history_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto& p = config.parameters[i];
        if (p.model.empty()) continue;
        auto [model, output] = models_.find(p.model);
        if (!model)
            throw config::ConfigError(p.file, p.model_line,
                                      "no sensor output '" + p.model + "' (" + models_.known_outputs() + ")");
        links_[i] = {model, output};
    }
    step(0.0);
}

ReferenceValue References::now(std::size_t parameter) const {
    const ModelLink& link = links_[parameter];
    if (!link.model) return {0, std::numeric_limits<double>::infinity(), false};
    const auto r = link.model->reference(link.output);
    return {r.expected, r.sigma, link.model->available(link.output)};
}

ReferenceValue References::at(std::size_t parameter, double t_s) const {
    ReferenceValue r = history_[parameter].at(t_s, config_->parameters[parameter].circular);
    if (fusions_.covers(parameter)) r.fused = fusions_.substitute(parameter, t_s, models_.state);
    return r;
}

void References::observe(std::size_t parameter, const Measurement& m, const Channel& channel) {
    if (!fusions_.covers(parameter) || channel.validator().health() != validate::Health::ok) return;
    if (!m.status_valid || !m.parity_ok) return;
    fusions_.observe(parameter, m.t_s, channel.last_decision().value, m.quantum, models_.state);
}

void References::set_bench_value(models::BenchQuantity q, double t_s, double value) {
    BenchSlot& b = bench_[static_cast<std::size_t>(q)];
    if (b.heard && t_s - b.t_s > 1e-3) {
        double change = value - b.value;
        if (q == models::BenchQuantity::heading_deg) change -= 360.0 * std::round(change / 360.0);
        b.slope = change / (t_s - b.t_s);
    }
    b.heard = true;
    b.t_s = t_s;
    b.value = value;
    any_bench_ = true;
}

void References::step(double t_s) {
    const double dt = t_s - t_s_;
    commanded_ = models_.truth->at(t_s);
    models_.state = commanded_;
    if (any_bench_) {
        std::array<models::BenchValue, 8> values{};
        std::size_t n = 0;
        for (std::size_t i = 0; i < bench_.size(); ++i) {
            const BenchSlot& b = bench_[i];
            if (!b.heard) continue;
            const double ahead = std::clamp(t_s - b.t_s, 0.0, 0.5);
            values[n++] = {static_cast<models::BenchQuantity>(i), b.value + b.slope * ahead};
        }
        models::apply_bench_truth(models_.state, std::span(values.data(), n));
    }
    for (auto& s : models_.sensors) s.model->step(models_.state, dt);
    fusions_.step(t_s, models_.state);
    for (std::size_t i = 0; i < history_.size(); ++i) history_[i].push(t_s, now(i));
    t_s_ = t_s;
    ++steps_;
}

}  // namespace hilgate::engine
