#include "bridge/campaign/cell_judge.hpp"

#include <chrono>
#include <cmath>
#include <unordered_map>

#include "bridge/campaign/emulated_streams.hpp"
#include "bridge/engine/model_setup.hpp"
#include "bridge/replay/replayer.hpp"
#include "models/truth/truth_state.hpp"

namespace hilgate::campaign {

namespace {

bool differs(const std::optional<replay::RecordedSample>& a, const std::optional<replay::RecordedSample>& b) {
    if (a.has_value() != b.has_value()) return true;
    if (!a) return false;
    return a->raw != b->raw ||
           !(a->measured == b->measured || (std::isnan(a->measured) && std::isnan(b->measured)));
}

// The cell's run: the engine's tick order (step, emulate, staleness) with the words received after the tick.
class CellRun {
  public:
    CellRun(const config::BridgeConfig& config, std::string_view target)
        : config_(config),
          setup_(engine::build_models(config)),
          replayer_(config, setup_.campaign->windows()),
          streams_(config, replayer_.streams()),
          target_(target) {
        setup_.campaign->set_lookup([this](std::string_view name) -> std::optional<double> {
            const auto& models = replayer_.references().models();
            if (name.starts_with("truth.")) return models::truth_value(models.state, name.substr(6));
            auto [model, output] = models.find(name);
            if (!model) return std::nullopt;
            return model->realisation(output);
        });
        const auto windows = setup_.campaign->windows();
        for (const auto& w : windows)
            if (w.target == target_) inject_s_ = std::min(inject_s_, w.start_s);
    }

    void run(double duration_s) {
        const double dt = 1.0 / config_.bench.model_rate_hz;
        while (replayer_.now_s() + dt <= duration_s + 1e-9) {
            replayer_.finish(replayer_.now_s() + dt);
            const double now = replayer_.now_s();
            for (auto& s : streams_.streams()) emulate(s, now);
        }
    }

    CellResult result() const {
        CellResult r;
        const auto summary = replayer_.summary();
        r.inject_s = inject_s_;
        r.applied_s = applied_s_;
        for (const auto& f : summary.faults) {
            if (f.fault.target != target_) continue;
            r.parameter = f.parameter;
            if (f.detected_s && (!r.detected_s || *f.detected_s < *r.detected_s)) {
                r.detected_s = f.detected_s;
                r.reasons = f.reasons;
            }
        }
        r.false_alarms = summary.false_alarms;
        r.end_s = replayer_.now_s();
        r.samples = replayer_.samples();
        r.model_steps = replayer_.model_steps();
        return r;
    }

  private:
    void emulate(EmulatedStream& s, double now) {
        if (s.next_emulate_s <= now) {
            s.next_emulate_s += s.emulate_period_s;
            if (s.next_emulate_s < now)
                s.next_emulate_s = now + s.emulate_period_s;  // as the engine: never burst
            auto produced = produce(s, now);
            if (s.emulate_period_s > 0) {
                if (produced) replayer_.feed(*produced);
                return;
            }
            polled_[s.parameter] = produced;
        }
        if (s.emulate_period_s > 0 || s.next_deliver_s > now) return;
        s.next_deliver_s += s.deliver_period_s;
        if (s.next_deliver_s < now) s.next_deliver_s = now + s.deliver_period_s;
        if (auto it = polled_.find(s.parameter); it != polled_.end() && it->second) {
            auto sample = *it->second;
            sample.t_capture_s = sample.t_decided_s = now;  // the poll's capture time
            replayer_.feed(sample);
        }
    }

    std::optional<replay::RecordedSample> produce(const EmulatedStream& s, double now) {
        const auto& key = config_.parameters[s.parameter].model;
        const auto& link = replayer_.references().link(s.parameter);
        if (!link.model || !link.model->available(link.output)) return std::nullopt;
        const double clean = link.model->realisation(link.output);
        const auto value = setup_.campaign->apply(key, now, clean);
        const auto fault = setup_.campaign->word_fault(key, now);
        std::optional<replay::RecordedSample> out;
        if (value) out = streams_.sample(s, now, *value, fault);
        if (!applied_s_ && key == target_ && now >= inject_s_ &&
            differs(out, streams_.sample(s, now, clean, engine::WordFault{})))
            applied_s_ = now;
        return out;
    }

    const config::BridgeConfig& config_;
    engine::ModelSetup setup_;
    replay::Replayer replayer_;
    EmulatedStreams streams_;
    std::string target_;
    double inject_s_ = INFINITY;
    std::optional<double> applied_s_;
    std::unordered_map<std::size_t, std::optional<replay::RecordedSample>> polled_;
};

}  // namespace

CellResult judge_config(const config::BridgeConfig& config, std::string_view target, double duration_s) {
    const auto t0 = std::chrono::steady_clock::now();
    CellResult r;
    try {
        CellRun run(config, target);
        run.run(duration_s);
        r = run.result();
    } catch (const std::exception& e) {
        r.error = e.what();
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

CellResult judge_cell(const CampaignConfig& c, const RowSpec& row, double magnitude, std::uint64_t seed,
                      double duration_s) {
    try {
        return judge_config(cell_config(c, row, magnitude, seed), row.target, duration_s);
    } catch (const std::exception& e) {
        CellResult r;
        r.error = e.what();
        r.inject_s = row.start_s;
        return r;
    }
}

}  // namespace hilgate::campaign
