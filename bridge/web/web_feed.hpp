#pragma once
// What the engine hands the web console: on the frame path every sample, health transition and fault edge
// is copied into a preallocated single-producer ring (a copy and a release store; a full ring is counted,
// never waited for). The console's thread drains them and decimates to its stream rate (StreamDecimator).
#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "bridge/engine/observer.hpp"
#include "bridge/record/spsc_ring.hpp"
#include "bridge/validate/ground_distance.hpp"

namespace hilgate::web {

struct SampleSlot {
    std::uint32_t parameter = 0;
    std::uint8_t health = 0;
    std::uint16_t reasons = 0;
    double t_s = 0, measured = 0, reference = 0, sigma = 0, residual = 0, ratio = 0;
};

// A health transition (kind health) or a fault window opening / closing (kind fault), names truncated.
struct EdgeSlot {
    enum class Kind : std::uint8_t { health, fault };
    Kind kind = Kind::health;
    std::uint8_t from = 0, to = 0;
    bool active = false;
    std::uint16_t reasons = 0;
    std::uint32_t parameter = 0;
    double t_s = 0;
    std::array<char, 48> name{}, target{};
};

class WebFeed final : public engine::RunObserver {
  public:
    WebFeed() : samples_(1u << 14), edges_(1024) {}
    void on_sample(const engine::SampleRecord& s) override;
    void on_health(const engine::HealthEvent& e) override;
    void on_fault(std::string_view name, std::string_view target, bool active, double t_s) override;
    bool wants_frames() const override { return false; }  // no raw frames: the engine builds none for it

    // Console thread.
    template <class F>
    std::size_t drain_samples(F&& f) { return samples_.drain(samples_.capacity(), f); }
    template <class F>
    std::size_t drain_edges(F&& f) { return edges_.drain(edges_.capacity(), f); }
    std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
    // The console's edges past its log's limit (EdgeLog::not_kept), for the status.
    void set_edges_not_kept(std::uint64_t n) { edges_not_kept_.store(n, std::memory_order_relaxed); }

    // "web" in ctl status (and so in /api/status): what the rings refused, the edges not kept. Engine thread.
    bool status(engine::ObserverStatus& out) const override;

  private:
    record::SpscRing<SampleSlot> samples_;
    record::SpscRing<EdgeSlot> edges_;
    std::atomic<std::uint64_t> dropped_{0}, edges_not_kept_{0};
};

// Many samples in, one frame per stream tick out: each parameter's latest values, and the worst health
// it had since the last frame (a SUSPECT blip between two frames still shows). Console thread only.
// A latitude or longitude parameter's array carries an 8th number, its metres per degree on the ground
// (validate::metres_per_degree at its latitude, null while that is unknown), so the page shows residuals
// and sigmas in metres as ctl's status table and the report do.
class StreamDecimator {
  public:
    explicit StreamDecimator(std::size_t parameters);
    explicit StreamDecimator(const std::vector<std::string>& models);  // the parameters' models, in order
    void absorb(const SampleSlot& s);
    // {"t":T,"p":[[measured,reference,sigma,residual,ratio,health,reasons(,metres_per_degree)],...]} (null
    // for NaN and for a parameter with no sample yet); resets the worst health to the latest.
    void frame_json(std::string& out);
    std::uint64_t absorbed() const { return absorbed_; }

  private:
    struct Latest {
        SampleSlot last;
        std::uint8_t worst = 0;
        bool seen = false;
        validate::PositionAxis axis = validate::PositionAxis::none;
        std::size_t latitude = 0;  // the parameter whose reference is this one's latitude (none: not found)
    };
    std::vector<Latest> latest_;
    double t_s_ = 0;
    std::uint64_t absorbed_ = 0;
};

// {"t":..,"kind":"health","p":3,"from":"OK","to":"FAILED","why":"residual"} or
// {"t":..,"kind":"fault","name":"..","target":"..","active":true}
std::string edge_json(const EdgeSlot& e);

}  // namespace hilgate::web
