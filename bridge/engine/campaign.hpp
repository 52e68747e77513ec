#pragma once
// The fault campaign of a run: the shared fault set of models/faults bound to model outputs (what emulated
// sensors transmit) and to bus words (SSM forcing, parity corruption, dropped words), with their schedules.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bridge/engine/bus_port.hpp"
#include "bridge/config/model_config.hpp"
#include "models/faults/activation.hpp"

namespace hilgate::engine {

struct FaultWindow {
    std::string name;    // "baro drift"
    std::string target;  // "<sensor>.<output>"
    std::string type;    // "drift", "ssm", ...
    double start_s = 0;
    double end_s = 0;    // +inf when it never ends
};

class Campaign {
public:
    virtual ~Campaign() = default;
    // Value faults on a model output's realisation; empty = dropout (nothing transmitted).
    virtual std::optional<double> apply(std::string_view target, double t_s, double value) = 0;
    virtual WordFault word_fault(std::string_view target, double t_s) = 0;
    virtual std::vector<FaultWindow> windows() const = 0;
    // Changes whenever windows() would: a fault injected or cleared, a trigger fired (cache windows() on it).
    virtual std::uint64_t revision() const = 0;
    // A named event (a GPIO trigger, a command) at t_s: starts the faults whose trigger is that event.
    virtual void notify_event(std::string_view name, double t_s) = 0;
    // Named values for condition triggers ("truth.height_m", "<sensor>.<output>").
    virtual void set_lookup(models::ValueLookup lookup) = 0;
    // Run-time control (hilgate ctl): faults parsed with the same rules as [[fault]], and their removal.
    virtual void inject(const config::ModelConfig& faults) = 0;
    // The cleared faults stay in windows(), ended at t_s, so the summary still accounts for them.
    virtual std::size_t clear_injected(double t_s) = 0;
};

}  // namespace hilgate::engine
