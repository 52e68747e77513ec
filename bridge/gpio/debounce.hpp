#pragma once
// Time-based debounce of one discrete: a new level is accepted once the raw signal has held it for the
// whole window. It is event-driven (no sampling): the caller feeds raw edges and calls on_time() at
// deadline(). An accepted change carries the time of the raw edge that began the stable level, so the
// parameter's capture time is the kernel's edge timestamp, not the moment the window closed.
#include <chrono>
#include <cstdint>
#include <optional>

#include "drivers/gpiod/gpio_backend.hpp"

namespace hilgate::gpio {

struct LevelChange {
    int level = 0;
    int previous = 0;
    Timestamp t{};  // when the raw signal reached `level` for good
};

class Debouncer {
  public:
    Debouncer(std::chrono::nanoseconds window, int level, Timestamp t);

    // A raw edge left the line at `raw_level` at time t. With a zero window the change is immediate.
    std::optional<LevelChange> on_raw(int raw_level, Timestamp t);
    // Accepts a pending level whose window has closed by `now`.
    std::optional<LevelChange> on_time(Timestamp now);
    // When on_time() next has something to accept; nullopt when nothing is pending.
    std::optional<Timestamp> deadline() const;

    int level() const { return stable_; }
    int raw_level() const { return raw_; }
    std::chrono::nanoseconds window() const { return window_; }
    // Raw excursions that reverted before the window closed (bounces, glitches).
    std::uint64_t rejected() const { return rejected_; }

  private:
    LevelChange accept();

    std::chrono::nanoseconds window_;
    int stable_;
    int raw_;
    Timestamp raw_since_;
    bool pending_ = false;
    std::uint64_t rejected_ = 0;
};

}  // namespace hilgate::gpio
