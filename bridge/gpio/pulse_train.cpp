#include "bridge/gpio/pulse_train.hpp"

#include <cmath>

namespace hilgate::gpio {

namespace {
// k * 1e15 overflows 64 bits after a few hours at high rates.
__extension__ typedef __int128 Wide;
constexpr std::int64_t kUhzNsPerPulse = 1'000'000'000'000'000;  // 1 s in ns times 1e6 (micro-hertz)
}  // namespace

tl::expected<PulseTrain, std::string> PulseTrain::make(double rate_hz, std::chrono::nanoseconds width,
                                                       Timestamp origin) {
    if (!(rate_hz > 0.0) || rate_hz > 1e6)
        return tl::unexpected(std::string("pulse rate must be in (0, 1e6] Hz"));
    const auto rate_uhz = static_cast<std::int64_t>(std::llround(rate_hz * 1e6));
    if (rate_uhz <= 0) return tl::unexpected(std::string("pulse rate is below 1 micro-hertz"));
    const auto period_ns = kUhzNsPerPulse / rate_uhz;
    if (width.count() <= 0 || width.count() >= period_ns)
        return tl::unexpected("pulse width " + std::to_string(width.count()) + " ns must be in (0, period " +
                              std::to_string(period_ns) + " ns)");
    return PulseTrain(rate_uhz, width, origin);
}

PulseTrain::PulseTrain(std::int64_t rate_uhz, std::chrono::nanoseconds width, Timestamp origin)
    : rate_uhz_(rate_uhz), width_(width), origin_(origin), deadline_(origin) {}

Timestamp PulseTrain::rising_edge(std::int64_t k) const {
    const Wide offset = static_cast<Wide>(k) * kUhzNsPerPulse / rate_uhz_;
    return origin_ + std::chrono::nanoseconds(static_cast<std::int64_t>(offset));
}

std::int64_t PulseTrain::pulse_index(Timestamp t) const {
    if (t < origin_) return -1;
    const Wide elapsed = (t - origin_).count();
    auto k = static_cast<std::int64_t>(elapsed * rate_uhz_ / kUhzNsPerPulse);
    // The floor of the inverse can be one off the floor used by rising_edge(); settle it exactly.
    while (rising_edge(k + 1) <= t) ++k;
    while (k > 0 && rising_edge(k) > t) --k;
    return k;
}

int PulseTrain::level_at(Timestamp t) const {
    const auto k = pulse_index(t);
    return (k >= 0 && t < falling_edge(k)) ? 1 : 0;
}

int PulseTrain::on_time(Timestamp now) {
    if (now > deadline_ && now - deadline_ > max_lateness_) max_lateness_ = now - deadline_;
    const auto k = pulse_index(now);
    const int level = (k >= 0 && now < falling_edge(k)) ? 1 : 0;
    if (k > accounted_) {
        const auto skipped = k - accounted_ - (level ? 1 : 0);  // pulse k itself is missed when already over
        missed_ += static_cast<std::uint64_t>(skipped);
        if (level) ++pulses_;
        accounted_ = k;
    }
    deadline_ = level ? falling_edge(k) : rising_edge(k + 1);
    return level;
}

void PulseTrain::resync(Timestamp now) {
    accounted_ = pulse_index(now);
    deadline_ = rising_edge(accounted_ + 1);
}

}  // namespace hilgate::gpio
