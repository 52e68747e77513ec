#pragma once
// The run's [[stimulus]] devices seen from the engine: set-points from the commanded truth on each model tick
// (into each worker's mailbox: no lock, no syscall), and what the workers report, drained when their eventfd
// wakes the loop: readbacks (the truth from the bench, with their capture times), settle and device states (the
// gates of the parameters they feed), and the command / reply traffic for the record.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/event_loop.hpp"
#include "bridge/engine/observer.hpp"
#include "bridge/stimulus/worker.hpp"
#include "models/truth/bench_truth.hpp"

namespace hilgate::engine {

struct StimulusQuantityState {
    double commanded_si = 0;  // last set-point sent, after clamping
    double actual_si = 0;     // last readback
    double t_s = -1;          // its capture time (run time); < 0: nothing read back yet
    stimulus::SettleState settle = stimulus::SettleState::moving;
    std::uint64_t readbacks = 0;
    std::uint64_t timeouts = 0;  // episodes that passed max_wait_s (stimulus faults)
    double unsettled_s = 0;      // run seconds spent not settled
};

class Stimuli {
  public:
    struct Readback {
        std::size_t device, quantity;
        models::BenchQuantity truth;
        double t_s, value_si;
    };
    // `open`: false builds everything and starts nothing (hilgate check).
    Stimuli(const config::BridgeConfig& config, bool open);
    ~Stimuli();

    bool empty() const { return devices_.empty(); }
    // The workers start; their eventfd joins the loop. `clock`: run time now; `speed`: run s per wall s.
    // `on_record`: every readback, state change and traffic line, for the observers (may be empty).
    void attach(EventLoop& loop, std::function<double()> clock, double speed,
                std::function<void(const Readback&)> on_readback,
                std::function<void(const StimulusRecord&)> on_record);
    // Model tick: the set-points from the commanded (profile or CSV) truth.
    void command(const models::TruthState& commanded);
    // The parameter's validation waits: a stimulus feeding it is not settled, or not running.
    bool gated(std::size_t parameter) const { return gated_[parameter]; }
    void stop();  // every worker sends its safe state and ends

    struct Device {
        const config::StimulusConfig* config;
        std::unique_ptr<stimulus::StimulusWorker> worker;
        stimulus::DeviceState state = stimulus::DeviceState::connecting;
        std::string why;           // the last state change's reason (the device's *IDN? reply when running)
        std::string last_failure;  // why it last became FAILED
        std::vector<StimulusQuantityState> quantities;
        std::vector<models::BenchQuantity> truth;  // per quantity, when its readback is the truth
        std::vector<bool> is_truth;
        std::vector<std::size_t> setpoint_index;  // into models::truth_quantities()
    };
    const std::vector<Device>& devices() const { return devices_; }
    std::uint64_t traffic_lines() const { return traffic_; }
    // Each quantity's stimulus faults for the summary ("adts.altitude did not settle within 30 s (2 times)").
    std::vector<std::string> faults() const;

  private:
    void on_readable();
    void update_gates();

    std::vector<Device> devices_;
    std::vector<bool> gated_;  // per parameter
    std::vector<std::vector<std::pair<std::size_t, std::size_t>>> feeders_;  // per parameter: (device, quantity)
    int fd_ = -1;
    std::function<double()> clock_;
    double speed_ = 1;
    std::function<void(const Readback&)> on_readback_;
    std::function<void(const StimulusRecord&)> on_record_;
    std::uint64_t traffic_ = 0;
    bool started_ = false;
};

}  // namespace hilgate::engine
