#pragma once
// What a run reports to whoever records it (the SQLite recorder, MQTT): every sample with its reference and
// decision, every health transition, and the counters at the end. Called on the frame path: implementations
// copy into a preallocated queue and do their I/O elsewhere (never block, count what they drop).
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bridge/engine/channel.hpp"
#include "bridge/engine/frame_record.hpp"

namespace hilgate::engine {

struct SampleRecord {
    std::size_t parameter;      // index into BridgeConfig::parameters
    double t_capture_s;         // simulation / run time of capture
    std::int64_t t_publish_ns;  // CLOCK_REALTIME when the decision was republished (UTC for records)
    std::uint32_t raw;          // the bus word / register value as received
    double measured;            // SI
    double expected;
    double sigma;
    double residual;
    double ratio;
    validate::Health health;
    std::uint16_t reasons;
    Decision decision;
    // No measurement: what went out on the model tick while the source was silent (a held value flagged
    // NCD, or a substitute); raw is 0 and measured, residual and ratio are NaN.
    bool silent = false;
    // The model time (the last tick) when it was decided: a polled value can be captured before a tick and
    // handed over after it. Replay steps to it, so its decisions are the live ones bit for bit.
    double t_decided_s = 0;
};

// The record of a measurement as channel `c` (parameter `i`) just decided it at model time `t_decided_s`.
inline SampleRecord measured_sample(const Channel& c, std::size_t i, const Measurement& m, double t_decided_s,
                                    std::int64_t t_publish_ns, const Decision& d) {
    const auto& v = c.validator();
    return {
        i,         m.t_s,      t_publish_ns, m.raw, m.value, c.last_expected(), c.last_sigma(), v.residual(),
        v.ratio(), v.health(), v.reasons(),  d,     false,   t_decided_s};
}

// The record of what channel `c` sent on the tick at `t_s` with no measurement (Channel::on_tick).
inline SampleRecord silent_sample(const Channel& c, std::size_t i, double t_s, std::int64_t t_publish_ns,
                                  const Decision& d) {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    const auto& v = c.validator();
    return {i,           t_s, t_publish_ns, 0,  nan, c.last_expected(), c.last_sigma(), nan, nan, v.health(),
            v.reasons(), d,   true,         t_s};
}

// What a [[stimulus]] device did: a readback (commanded and actual in SI, the settle state), a state change,
// or a line of its traffic. The views are valid during the call only.
struct StimulusRecord {
    enum class Kind : std::uint8_t { readback, state, command, reply, error };
    Kind kind = Kind::readback;
    double t_s = 0;               // run time (a readback's capture time)
    std::string_view device;      // [[stimulus]] name
    std::string_view quantity;    // the profile quantity (readback), else empty
    double commanded = 0, actual = 0;  // SI (readback)
    std::string_view settle;      // settled / moving / not settling (readback)
    std::string_view text;        // the state and why, or the command / reply / error line
};
const char* to_string(StimulusRecord::Kind k);

// What `ctl status` shows of an observer under `name` ("record"): its state, what went wrong, its counters.
struct ObserverStatus {
    std::string name;
    std::string state;
    std::string error;  // empty: nothing
    std::vector<std::pair<std::string_view, std::string>> texts;
    std::vector<std::pair<std::string_view, double>> values;
    std::vector<std::pair<std::string_view, std::uint64_t>> counters;
};

class RunObserver {
  public:
    virtual ~RunObserver() = default;
    virtual void on_sample(const SampleRecord& s) = 0;
    virtual void on_health(const HealthEvent& e) = 0;
    // A fault of the campaign became active / inactive (name as in the summary).
    virtual void on_fault(std::string_view name, std::string_view target, bool active, double t_s) = 0;
    // Every raw frame in and out, when the observer wants them (the recorder does; a publisher need not).
    virtual void on_frame(const FrameRecord&) {}
    // False: the engine need not build a FrameRecord per raw frame for this observer (the web console).
    virtual bool wants_frames() const { return true; }
    // Stimulus readbacks, states and traffic (the recorder keeps them; others may ignore them).
    virtual void on_stimulus(const StimulusRecord&) {}
    // Its part of the live status; false: it has none. Called on the engine's thread.
    virtual bool status(ObserverStatus&) const { return false; }
};

}  // namespace hilgate::engine
