#pragma once
// A periodic pulse (sync / PPS-like output) at a set rate and width. Edge k is computed from the origin,
// t0 + floor(k * 1 s / rate), never by adding a rounded period to the previous edge, so the train does not
// drift however long it runs (3 Hz stays on t0 + 1 s every third pulse). A late timer shortens a pulse
// but never shifts the ones after it; pulses whose whole high time passed unseen are counted as missed.
#include <chrono>
#include <cstdint>
#include <string>
#include <tl/expected.hpp>

#include "drivers/gpiod/gpio_backend.hpp"

namespace hilgate::gpio {

class PulseTrain {
  public:
    // rate in (0, 1 MHz], resolved to 1 micro-hertz; 0 < width < period.
    static tl::expected<PulseTrain, std::string> make(double rate_hz, std::chrono::nanoseconds width,
                                                      Timestamp origin);

    Timestamp rising_edge(std::int64_t k) const;  // pulse k's rising edge; pulse 0 rises at the origin
    Timestamp falling_edge(std::int64_t k) const { return rising_edge(k) + width_; }
    int level_at(Timestamp t) const;

    // When the line next has to change.
    Timestamp next_deadline() const { return deadline_; }
    // The timer fired at `now` (normally >= next_deadline()): returns the level the line must have now.
    int on_time(Timestamp now);
    // Skips to the first pulse rising after `now` without counting the ones in between as missed.
    void resync(Timestamp now);

    std::uint64_t pulses() const { return pulses_; }  // pulses driven high
    std::uint64_t missed() const { return missed_; }  // pulses never driven (the loop was too late)
    std::chrono::nanoseconds max_lateness() const { return max_lateness_; }

  private:
    PulseTrain(std::int64_t rate_uhz, std::chrono::nanoseconds width, Timestamp origin);
    std::int64_t pulse_index(
        Timestamp t) const;  // the last pulse that rose at or before t; -1 before the origin

    std::int64_t rate_uhz_;
    std::chrono::nanoseconds width_;
    Timestamp origin_;
    Timestamp deadline_;
    std::int64_t accounted_ = -1;  // the last pulse already driven or counted as missed
    std::uint64_t pulses_ = 0;
    std::uint64_t missed_ = 0;
    std::chrono::nanoseconds max_lateness_{0};
};

}  // namespace hilgate::gpio
