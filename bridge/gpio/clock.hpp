#pragma once
// The clock the GPIO logic reads. It must share the kernel's edge-event time base (CLOCK_MONOTONIC), so
// debounce windows and pulse deadlines compare with event timestamps; tests inject ManualClock and
// advance it instead of sleeping.
#include "drivers/gpiod/gpio_backend.hpp"

namespace hilgate::gpio {

class Clock {
  public:
    virtual ~Clock() = default;
    virtual Timestamp now() const = 0;
};

class MonotonicClock final : public Clock {
  public:
    Timestamp now() const override;
};

class ManualClock final : public Clock {
  public:
    explicit ManualClock(Timestamp start = Timestamp{0}) : now_(start) {}
    Timestamp now() const override { return now_; }
    void set(Timestamp t) { now_ = t; }
    void advance(std::chrono::nanoseconds d) { now_ += d; }

  private:
    Timestamp now_;
};

}  // namespace hilgate::gpio
