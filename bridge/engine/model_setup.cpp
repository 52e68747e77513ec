#include "bridge/engine/model_setup.hpp"

#include <cmath>

#include "bridge/config/model_config.hpp"
#include "models/errors/rng.hpp"

namespace hilgate::engine {

namespace {

// The [[fault]] entries of a configuration bound to the model outputs they target.
class ConfiguredCampaign final : public Campaign {
public:
    ConfiguredCampaign(const config::ModelConfig& mc, std::uint64_t run_seed) : run_seed_(run_seed) {
        add(mc, false);
        rng_ = models::Rng(run_seed ^ 0xB5F4u);
    }

    void inject(const config::ModelConfig& faults) override {
        add(faults, true);
        ++revision_;
    }
    std::uint64_t revision() const override { return revision_; }

    void notify_event(std::string_view name, double t_s) override {
        const auto notify = [&](auto& activation_owner, auto&& call) {
            const bool was = activation_owner.triggered();
            call();
            revision_ += was != activation_owner.triggered();
        };
        for (auto& t : targets_)
            for (auto& f : t.faults) notify(f.activation(), [&] { f.notify_event(name, t_s); });
        for (auto& b : bus_faults_) notify(b.fault.activation, [&] { b.fault.activation.notify_event(name, t_s); });
    }

    std::size_t clear_injected(double t_s) override {
        ++revision_;
        for (auto w : windows_of_injected()) {
            if (w.start_s > t_s) continue;  // never started: nothing happened
            w.end_s = std::min(w.end_s, t_s);
            cleared_.push_back(std::move(w));
        }
        std::size_t n = 0;
        for (auto& t : targets_) {
            for (std::size_t i = t.faults.size(); i-- > 0;) {
                if (!t.injected[i]) continue;
                t.faults.erase(t.faults.begin() + static_cast<std::ptrdiff_t>(i));
                t.injected.erase(t.injected.begin() + static_cast<std::ptrdiff_t>(i));
                ++n;
            }
        }
        for (std::size_t i = bus_faults_.size(); i-- > 0;) {
            if (!bus_injected_[i]) continue;
            bus_faults_.erase(bus_faults_.begin() + static_cast<std::ptrdiff_t>(i));
            bus_injected_.erase(bus_injected_.begin() + static_cast<std::ptrdiff_t>(i));
            ++n;
        }
        return n;
    }

    std::optional<double> apply(std::string_view target, double t_s, double value) override {
        Target* t = find(target);
        if (!t) return value;
        for (auto& f : t->faults) {
            const bool was = f.activation().triggered();
            f.evaluate_trigger(t_s, lookup_);
            revision_ += was != f.activation().triggered();
        }
        return models::apply_faults(t->faults, t_s, value, t->rng);
    }

    WordFault word_fault(std::string_view target, double t_s) override {
        WordFault out;
        for (auto& b : bus_faults_) {
            if (b.fault.target != target) continue;
            const bool was = b.fault.activation.triggered();
            b.fault.activation.evaluate(t_s, lookup_);
            revision_ += was != b.fault.activation.triggered();
            if (!b.fault.activation.active(t_s)) continue;
            std::visit(
                [&](const auto& kind) {
                    using K = std::decay_t<decltype(kind)>;
                    if constexpr (std::is_same_v<K, models::SsmForcing>) out.force_ssm = kind.ssm;
                    if constexpr (std::is_same_v<K, models::ParityCorruption>)
                        out.corrupt_parity |= rng_.uniform() < kind.probability;
                    if constexpr (std::is_same_v<K, models::FrameDrop>) out.drop |= rng_.uniform() < kind.probability;
                },
                b.fault.kind);
        }
        return out;
    }

    std::vector<FaultWindow> windows() const override {
        std::vector<FaultWindow> out = collect(false);
        out.insert(out.end(), cleared_.begin(), cleared_.end());
        return out;
    }

    std::vector<FaultWindow> windows_of_injected() const { return collect(true); }

    // The windows of the configured faults, or (injected_only) of those added at run time.
    std::vector<FaultWindow> collect(bool injected_only) const {
        std::vector<FaultWindow> out;
        for (const auto& t : targets_) {
            for (std::size_t i = 0; i < t.faults.size(); ++i) {
                if (injected_only && !t.injected[i]) continue;
                const auto& f = t.faults[i];
                const auto& a = f.activation();
                if (!a.triggered()) continue;
                const double base = a.trigger().kind == models::Trigger::Kind::time ? 0.0 : a.trigger_time_s();
                out.push_back({std::string(models::to_string(f.spec().type)) + " " + t.name, t.name,
                               std::string(models::to_string(f.spec().type)), base + a.schedule().start_s,
                               base + a.schedule().end_s});
            }
        }
        for (std::size_t i = 0; i < bus_faults_.size(); ++i) {
            if (injected_only && !bus_injected_[i]) continue;
            const auto& b = bus_faults_[i];
            const auto& a = b.fault.activation;
            if (!a.triggered()) continue;
            const double base = a.trigger().kind == models::Trigger::Kind::time ? 0.0 : a.trigger_time_s();
            const std::string kind(models::bus_fault_name(b.fault.kind));
            out.push_back({kind + " " + b.fault.target, b.fault.target, kind, base + a.schedule().start_s,
                           base + a.schedule().end_s});
        }
        return out;
    }

    void set_lookup(models::ValueLookup lookup) override { lookup_ = std::move(lookup); }

private:
    struct Target {
        std::string name;
        std::vector<models::Fault> faults;
        models::Rng rng;
        std::vector<bool> injected;  // beside faults: added at run time (cleared by `hilgate ctl clear`)
    };
    void add(const config::ModelConfig& mc, bool injected) {
        for (const auto& f : mc.faults) {
            Target* target = find(f.target);
            if (!target) {
                targets_.push_back(
                    Target{f.target, {}, models::Rng(run_seed_ ^ std::hash<std::string>{}(f.target)), {}});
                target = &targets_.back();
            }
            target->faults.push_back(config::build_fault(f));
            target->injected.push_back(injected);
        }
        for (const auto& b : mc.bus_faults) {
            bus_faults_.push_back(b);
            bus_injected_.push_back(injected);
        }
    }
    std::uint64_t run_seed_;
    std::uint64_t revision_ = 0;
    std::vector<bool> bus_injected_;
    std::vector<FaultWindow> cleared_;
    Target* find(std::string_view name) {
        for (auto& t : targets_)
            if (t.name == name) return &t;
        return nullptr;
    }
    std::vector<Target> targets_;
    std::vector<config::BusFaultConfig> bus_faults_;
    models::Rng rng_;
    models::ValueLookup lookup_ = [](std::string_view) { return std::nullopt; };
};

}  // namespace

ModelSetup build_models(const config::BridgeConfig& config) {
    const config::ModelConfig mc = config::parse_model_config(config.document, config.path);
    const std::uint64_t run_seed = config.bench.seed;
    ModelSetup setup;
    setup.models.truth = config::build_truth(mc.truth);
    for (const auto& s : mc.sensors)
        setup.models.sensors.push_back(NamedSensor{s.name, s.type, config::build_sensor(s, run_seed), s.rate_hz});
    setup.campaign = std::make_unique<ConfiguredCampaign>(mc, run_seed);
    return setup;
}

}  // namespace hilgate::engine
