#pragma once
// An emulated stimulus instrument that obeys a profile's command set (`hilgate emulate testset`): the IEEE
// 488.2 common commands, an error queue, each quantity a slew-rate-limited controller with a small first-order
// settle, measured values with noise, the at-set-point status bits, limits and the safe state, and fault
// switches for tests. Pure: the caller feeds lines and the time, and writes the replies.
#include <cstdint>
#include <deque>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "bridge/stimulus/profile.hpp"

namespace hilgate::stimulus {

struct InstrumentSettings {
    double noise = 0.05;        // measured-value noise, as a fraction of each quantity's tolerance (1 sigma)
    double settle_tau_s = 0.2;  // the controller's first-order approach near the target
    double dwell_s = 0.5;       // in tolerance this long before the at-set-point bit is set
    std::uint64_t seed = 1;
    // Faults, active from fault_at_s for fault_for_s (<= 0: to the end):
    double fault_at_s = -1;  // < 0: no fault
    double fault_for_s = 0;
    bool no_response = false;  // never answers
    double leak = 0;           // the first quantity drifts up by this many device units per second
    bool stuck = false;        // actual values stop moving
};

class Instrument {
  public:
    Instrument(Profile profile, InstrumentSettings settings);

    // One received line (commands joined by ';' run in order); the reply line, if any query answered.
    std::optional<std::string> handle(std::string_view line, double t_s);
    void step(double t_s);  // the controllers to time t_s

    double actual(std::size_t q) const { return quantities_[q].actual; }
    double target(std::size_t q) const { return quantities_[q].target; }
    bool controlling() const { return mode_ == Mode::control; }
    bool fault_active(double t_s) const;
    const Profile& profile() const { return profile_; }

  private:
    enum class Mode : std::uint8_t { measure, control, hold };
    struct Quantity {
        double actual = 0, target = 0, rate = 0;  // device units, rate per second
        double in_since = -1;
    };
    std::optional<std::string> one(std::string_view command, double t_s);
    void push_error(int code, std::string_view text);
    void go_to_ground();
    std::uint32_t status_bits(double t_s) const;

    Profile profile_;
    InstrumentSettings settings_;
    std::vector<Quantity> quantities_;
    std::vector<double> ground_;  // per quantity: where go-to-ground takes it
    Mode mode_ = Mode::measure;
    std::deque<std::string> errors_;
    double t_s_ = 0;
    std::mt19937_64 rng_;
    std::normal_distribution<double> noise_{0.0, 1.0};
};

}  // namespace hilgate::stimulus
