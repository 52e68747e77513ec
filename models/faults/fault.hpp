#pragma once
// One shared fault set for any scalar stream (a model output or a republished parameter), after PX4's
// failure_injection: the bridge applies it, drivers never see it.
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "models/errors/rng.hpp"
#include "models/faults/activation.hpp"

namespace hilgate::models {

enum class FaultType {
    bias,
    drift,
    scale,
    noise,
    stuck,
    dropout,
    delay,
    spike,
    quantise,
    intermittent,
    oscillation
};
std::string_view to_string(FaultType t);
bool parse_fault_type(std::string_view text, FaultType& out);
// Every `type` a [[fault]] takes: the value faults, then the bus faults (bus_faults.hpp).
std::vector<std::string_view> fault_type_names();

struct FaultSpec {
    FaultType type = FaultType::bias;
    // bias: offset; scale: factor; noise: sigma; spike: amplitude; quantise: step; oscillation: amplitude;
    // stuck: the frozen value if set (else the value when the fault starts).
    double value = 0.0;
    bool has_value = false;
    double rate_per_s = 0.0;         // drift: value change per second of the window
    double delay_s = 0.0;            // delay
    double probability = 0.0;        // spike: per sample
    std::vector<double> times_s;     // spike: at these times (after the trigger), one sample each
    double on_s = 1.0, off_s = 1.0;  // intermittent: output present for on_s, dropped for off_s
    double frequency_hz = 1.0;       // oscillation
    double phase_deg = 0.0;
    Schedule schedule;
    Trigger trigger;
};

class Fault {
  public:
    // Keeps up to delay_capacity samples for the delay fault (allocated once, here).
    explicit Fault(FaultSpec spec, std::size_t delay_capacity = 4096);
    void evaluate_trigger(double t_s, const ValueLookup& lookup) { activation_.evaluate(t_s, lookup); }
    void notify_event(std::string_view name, double t_s) { activation_.notify_event(name, t_s); }
    bool active(double t_s) const { return activation_.active(t_s); }
    double intensity(double t_s) const { return activation_.intensity(t_s); }
    // The faulty value, or nullopt for a dropped sample. Samples must come in time order.
    std::optional<double> apply(double t_s, double value, Rng& rng);
    const FaultSpec& spec() const { return spec_; }
    const Activation& activation() const { return activation_; }
    std::uint64_t dropped() const { return dropped_; }            // samples this fault removed
    std::uint64_t delay_overflows() const { return overflows_; }  // delay history lost to the capacity

  private:
    std::optional<double> delayed(double t_s, double value);
    FaultSpec spec_;
    Activation activation_;
    std::vector<std::array<double, 2>> history_;  // ring buffer of (t, value)
    std::size_t head_ = 0, size_ = 0;
    bool was_active_ = false;
    double stuck_value_ = 0.0;
    std::size_t next_spike_ = 0;
    std::uint64_t dropped_ = 0, overflows_ = 0;
};

// Applies faults in order; an empty result from one ends the chain (dropout).
std::optional<double> apply_faults(std::vector<Fault>& faults, double t_s, double value, Rng& rng);

}  // namespace hilgate::models
