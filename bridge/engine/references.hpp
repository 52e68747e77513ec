#pragma once
// The reference side of a run, shared by the live engine and replay: the truth and the sensor models stepped
// on the model tick, each parameter's link to the model output that is its reference, and a short history of
// references per parameter so that a sample is compared with the reference at its capture time.
#include <array>
#include <cstdint>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/channel.hpp"
#include "bridge/engine/fusion.hpp"
#include "bridge/engine/model_set.hpp"
#include "bridge/engine/reference_history.hpp"
#include "models/truth/bench_truth.hpp"

namespace hilgate::engine {

// A parameter's link to the sensor model output that is its reference (none: no model named).
struct ModelLink {
    models::SensorModel* model = nullptr;
    std::size_t output = 0;
};

class References {
public:
    // Links every parameter's `model`; an unknown output is a ConfigError at its line. Steps to t = 0.
    References(ModelSet models, const config::BridgeConfig& config);

    void step(double t_s);  // truth and every sensor to t_s, then each parameter's reference into its history
    // Truth from the bench: from the next step, `q` is this value (captured at t_s, extrapolated at its
    // measured rate for up to 0.5 s) instead of the profile's.
    void set_bench_value(models::BenchQuantity q, double t_s, double value);
    // The truth as the profile or CSV commands it, before the bench's values replace it (the set-points).
    const models::TruthState& commanded() const { return commanded_; }
    // Interpolated at a capture time, with the fused substitute when a [[fusion]] has this parameter.
    ReferenceValue at(std::size_t parameter, double t_s) const;
    // After the channel judged a measurement: a healthy one feeds the fusions (a failed sensor must not).
    void observe(std::size_t parameter, const Measurement& m, const Channel& channel);
    const Fusions& fusions() const { return fusions_; }
    const ModelLink& link(std::size_t parameter) const { return links_[parameter]; }
    ModelSet& models() { return models_; }
    const ModelSet& models() const { return models_; }
    double t_s() const { return t_s_; }
    std::uint64_t steps() const { return steps_; }

private:
    ReferenceValue now(std::size_t parameter) const;

    const config::BridgeConfig* config_;
    struct BenchSlot {
        bool heard = false;
        double t_s = 0, value = 0, slope = 0;
    };
    ModelSet models_;
    models::TruthState commanded_;
    std::array<BenchSlot, 8> bench_{};  // by BenchQuantity
    bool any_bench_ = false;
    std::vector<ModelLink> links_;
    std::vector<ReferenceHistory> history_;
    Fusions fusions_;
    double t_s_ = 0;
    std::uint64_t steps_ = 0;
};

}  // namespace hilgate::engine
