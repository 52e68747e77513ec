#pragma once
// When a fault is active: a schedule (start, end, ramp-in, repeat) relative to a trigger (a time, a condition
// on a named value, or an external event). Shared by value faults and bus-level faults.
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

namespace hilgate::models {

struct Schedule {
    double start_s = 0.0;  // after the trigger (time trigger: absolute run time)
    double end_s = std::numeric_limits<double>::infinity();
    double ramp_s = 0.0;    // linear ramp-in of the fault's magnitude from each window's start
    double repeat_s = 0.0;  // > 0: the window [start, end) repeats with this period
};

enum class Compare { less, less_equal, greater, greater_equal, equal, not_equal };
bool parse_compare(std::string_view text, Compare& out);
std::string_view to_string(Compare c);

struct Trigger {
    enum class Kind { time, condition, event };
    Kind kind = Kind::time;
    std::string value_name;  // condition: e.g. "truth.height_above_terrain_m" or "baro.altitude_m"
    Compare compare = Compare::greater;
    double threshold = 0.0;
    std::string event;  // event: its name
};

// Looks up a named value for condition triggers (the bridge supplies it); nullopt = not known now.
using ValueLookup = std::function<std::optional<double>(std::string_view)>;

class Activation {
  public:
    Activation() = default;
    Activation(Schedule schedule, Trigger trigger);
    // Condition triggers: evaluates the condition; the first time it holds, the schedule starts from t_s.
    void evaluate(double t_s, const ValueLookup& lookup);
    // Event triggers: an event with this name at t_s starts the schedule (the first one).
    void notify_event(std::string_view name, double t_s);
    bool triggered() const { return triggered_; }
    double trigger_time_s() const { return trigger_t_; }
    bool active(double t_s) const;
    // Magnitude factor in [0, 1] (ramp-in), 0 when inactive.
    double intensity(double t_s) const;
    // Time since the current window opened (for drift and oscillation); 0 when inactive.
    double window_age_s(double t_s) const;
    const Schedule& schedule() const { return schedule_; }
    const Trigger& trigger() const { return trigger_; }

  private:
    Schedule schedule_;
    Trigger trigger_;
    bool triggered_ = true;
    double trigger_t_ = 0.0;
};

}  // namespace hilgate::models
