#pragma once
// What a run reports to whoever records it (the SQLite recorder, MQTT): every sample with its reference and
// decision, every health transition, and the counters at the end. Called on the frame path: implementations
// copy into a preallocated queue and do their I/O elsewhere (never block, count what they drop).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "bridge/engine/channel.hpp"
#include "bridge/engine/frame_record.hpp"

namespace hilgate::engine {

struct SampleRecord {
    std::size_t parameter;       // index into BridgeConfig::parameters
    double t_capture_s;          // simulation / run time of capture
    std::int64_t t_publish_ns;   // CLOCK_REALTIME when the decision was republished (UTC for records)
    std::uint32_t raw;           // the bus word / register value as received
    double measured;             // SI
    double expected;
    double sigma;
    double residual;
    double ratio;
    validate::Health health;
    std::uint16_t reasons;
    Decision decision;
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
};

}  // namespace hilgate::engine
