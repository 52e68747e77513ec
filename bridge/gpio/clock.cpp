#include "bridge/gpio/clock.hpp"

#include <time.h>

namespace hilgate::gpio {

Timestamp MonotonicClock::now() const {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
}

}  // namespace hilgate::gpio
