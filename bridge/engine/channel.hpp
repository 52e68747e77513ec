#pragma once
// One parameter's path through the bridge: measurement -> validation against the reference -> correction ->
// what to republish. Pure (no I/O): the engine feeds it measurements and ticks, and publishes its decisions.
#include <cstdint>
#include <optional>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/validate/validator.hpp"

namespace hilgate::engine {

enum class PublishStatus : std::uint8_t { normal, ncd, failure_warning, test };

struct Measurement {
    double t_s = 0;
    double value = 0;         // SI (angles in degrees)
    double quantum = 0;       // the bus resolution in SI: adds quantum^2/12 to the variance
    bool status_valid = true;  // SSM / status said the data are usable
    bool failure_declared = false;
    bool parity_ok = true;
    std::uint32_t raw = 0;
};

struct ReferenceValue {
    double expected = 0;
    double sigma = 0;
    bool available = true;
    std::optional<double> fused = std::nullopt;  // what a [[fusion]] of the other sensors makes of it: the first substitute
    bool paused = false;  // the stimulus feeding it is not settled: the sample is not judged
};

struct Decision {
    double value = 0;
    PublishStatus status = PublishStatus::normal;
    bool substituted = false;
    bool fused = false;  // substituted by a fusion of the other sensors, not by the reference model
};

// A health transition with the parameter it happened to, for the record and the summary.
struct HealthEvent {
    std::size_t parameter;
    validate::Transition transition;
};

class Channel {
public:
    Channel(const config::ParameterConfig& config, double min_interval_s, double max_interval_s,
            double latency_allowance_s);

    Decision on_measurement(const Measurement& m, const ReferenceValue& ref, std::vector<HealthEvent>& events,
                            std::size_t index);
    // Staleness between samples; while stale, returns a decision to republish at the stream's nominal interval:
    // the substitute once FAILED, before that (or with on_failed = pass / hold) the last value flagged NCD.
    std::optional<Decision> on_tick(double t_s, const ReferenceValue& ref, std::vector<HealthEvent>& events,
                                    std::size_t index);

    const config::ParameterConfig& config() const { return *config_; }
    const validate::Validator& validator() const { return validator_; }
    const validate::BiasEstimator& bias() const { return bias_; }
    double last_measured() const { return last_measured_; }
    const Decision& last_decision() const { return last_decision_; }
    double last_expected() const { return last_expected_; }
    double last_sigma() const { return last_sigma_; }
    std::uint64_t substituted() const { return substituted_; }
    std::uint64_t fused() const { return fused_; }  // of which from a fusion

private:
    Decision decide(double measured, const ReferenceValue& ref, double t_s);
    double wrap(double residual) const;

    const config::ParameterConfig* config_;
    validate::Validator validator_;
    validate::BiasEstimator bias_;
    double last_measured_ = 0, last_expected_ = 0, last_sigma_ = 0, last_t_ = 0, last_substitute_t_ = -1e300;
    double min_interval_s_, max_interval_s_;
    Decision last_decision_;
    std::uint64_t substituted_ = 0, fused_ = 0;
};

}  // namespace hilgate::engine
