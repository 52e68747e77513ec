#pragma once
// Whether a stimulus quantity is at its set-point: from the device's own flag (status bit, in-limits reply) or
// hilgate's rule - within tolerance continuously for a dwell time - and a maximum wait, after which a
// stimulus that has not settled is a stimulus fault (the sensor it feeds is not blamed). Pure: time comes in.
#include <cstdint>
#include <optional>

namespace hilgate::stimulus {

struct SettleSettings {
    double tolerance = 0;    // device units; |actual - commanded| within it counts as in tolerance
    double dwell_s = 1.0;    // in tolerance this long before it is settled
    double max_wait_s = 30;  // unsettled longer than this: a stimulus fault
};

enum class SettleState : std::uint8_t { settled, moving, timed_out };
const char* to_string(SettleState s);

class SettleTracker {
  public:
    explicit SettleTracker(SettleSettings s = {}) : settings_(s) {}
    // `device_says`: the device's at-set-point flag when it has one (then tolerance is not used).
    SettleState update(double t_s, double commanded, double actual, std::optional<bool> device_says);
    SettleState state() const { return state_; }
    std::uint64_t timeouts() const { return timeouts_; }  // episodes that passed the maximum wait
    double unsettled_since_s() const { return unsettled_since_; }

  private:
    SettleSettings settings_;
    SettleState state_ = SettleState::moving;
    double in_since_ = -1, unsettled_since_ = -1;
    std::uint64_t timeouts_ = 0;
};

}  // namespace hilgate::stimulus
