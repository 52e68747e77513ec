#pragma once
// Replay: recorded measurements through the same validation the engine runs (Channel: validator, bias
// correction, decision; ReferenceHistory; the configuration's sensor models stepped on the model tick), with
// no event loop and no buses. Feed samples in arrival order; the models advance to each capture time as the
// engine's tick would have advanced them, and every step ticks the channels (staleness). Observers see what a
// live run's observers see. Pure and deterministic: the same recording and configuration give the same result.
#include <cstdint>
#include <memory>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/campaign.hpp"
#include "bridge/engine/channel.hpp"
#include "bridge/engine/model_set.hpp"
#include "bridge/engine/observer.hpp"
#include "bridge/engine/references.hpp"
#include "bridge/engine/summary.hpp"
#include "bridge/replay/recorded_stimulus.hpp"
#include "bridge/replay/recorded_stream.hpp"

namespace hilgate::replay {

class Replayer {
public:
    // `windows`: the fault campaign as recorded (what really happened), for the fault edges and the summary.
    Replayer(const config::BridgeConfig& config, std::vector<engine::FaultWindow> windows);

    void add_observer(engine::RunObserver* o) { observers_.push_back(o); }
    // The record's stimulus readbacks: the truth the bench applied, and the settle states that gate validation.
    void set_stimulus(RecordedStimulus s) { stimulus_ = std::move(s); }
    std::uint64_t stimulus_readbacks() const { return stimulus_.applied(); }
    // One recorded sample; the models are stepped up to its capture time first. Samples of an unknown
    // parameter (a configuration with fewer parameters) are counted and skipped.
    void feed(const RecordedSample& s);
    // Steps the models (and the staleness ticks) to the end of the recording.
    void finish(double end_s);

    engine::Summary summary() const;
    const std::vector<engine::Channel>& channels() const { return channels_; }
    const std::vector<engine::HealthEvent>& events() const { return events_; }
    const std::vector<engine::FaultWindow>& windows() const { return windows_; }
    double now_s() const { return refs_.t_s(); }
    // The models as stepped, and the streams' bus encodings: what an in-process campaign cell emulates from.
    const engine::References& references() const { return refs_; }
    const RecordedStreams& streams() const { return streams_; }
    std::uint64_t model_steps() const { return refs_.steps(); }
    std::uint64_t samples() const { return samples_; }
    std::uint64_t skipped() const { return skipped_; }

private:
    void step_to(double t_s);
    void report_events();

    const config::BridgeConfig* config_;
    engine::References refs_;
    RecordedStreams streams_;
    RecordedStimulus stimulus_;
    std::vector<engine::Channel> channels_;
    std::vector<engine::FaultWindow> windows_;
    std::vector<bool> fault_active_;
    std::vector<engine::HealthEvent> events_;
    std::vector<engine::RunObserver*> observers_;
    std::size_t events_reported_ = 0;
    double model_dt_s_ = 0.01;
    std::uint64_t samples_ = 0, skipped_ = 0;
};

}  // namespace hilgate::replay
