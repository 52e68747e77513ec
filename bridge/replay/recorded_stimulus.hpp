#pragma once
// A record's stimulus readbacks, replayed: the truth the bench applied (into the references, as the live run
// put it) and the settle and device states that paused the validation of the parameters they feed, in time
// order. A record without a stimulus table, or a configuration without [[stimulus]], replays without them.
#include <cstdint>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/references.hpp"
#include "bridge/record/sqlite_db.hpp"

namespace hilgate::replay {

class RecordedStimulus {
  public:
    RecordedStimulus() = default;
    RecordedStimulus(record::Database& db, const config::BridgeConfig& config);

    // Everything recorded up to t_s: readbacks into `refs`' bench truth, states into the gates.
    void advance(double t_s, engine::References& refs);
    bool gated(std::size_t parameter) const { return parameter < gated_.size() && gated_[parameter]; }
    std::uint64_t applied() const { return applied_; }  // readbacks put into the truth so far

  private:
    struct Slot {
        std::size_t device;
        bool is_truth;
        models::BenchQuantity truth;
        bool settled = false;
    };
    struct Row {
        double t_s;
        std::size_t slot;  // kState: a device state row
        std::size_t device;
        double actual;
        bool settled_or_running;
    };
    static constexpr std::size_t kState = ~std::size_t{0};
    void update_gates();

    std::vector<Slot> slots_;
    std::vector<bool> running_;  // per device
    std::vector<std::vector<std::size_t>> feeders_;  // per parameter: slots
    std::vector<bool> gated_;
    std::vector<Row> rows_;
    std::size_t next_ = 0;
    std::uint64_t applied_ = 0;
};

}  // namespace hilgate::replay
