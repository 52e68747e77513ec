#include "bridge/gpio/debounce.hpp"

namespace hilgate::gpio {

Debouncer::Debouncer(std::chrono::nanoseconds window, int level, Timestamp t)
    : window_(window < std::chrono::nanoseconds{0} ? std::chrono::nanoseconds{0} : window),
      stable_(level ? 1 : 0),
      raw_(stable_),
      raw_since_(t) {}

LevelChange Debouncer::accept() {
    const LevelChange change{raw_, stable_, raw_since_};
    stable_ = raw_;
    pending_ = false;
    return change;
}

std::optional<LevelChange> Debouncer::on_raw(int raw_level, Timestamp t) {
    raw_level = raw_level ? 1 : 0;
    // An edge read late (its window closed before this next edge) still counts as stable.
    std::optional<LevelChange> accepted;
    if (pending_ && t - raw_since_ >= window_) accepted = accept();
    if (raw_level == raw_) return accepted;
    raw_ = raw_level;
    raw_since_ = t;
    if (window_.count() == 0) return accept();
    if (raw_ == stable_) {
        pending_ = false;
        ++rejected_;
    } else {
        pending_ = true;
    }
    return accepted;
}

std::optional<LevelChange> Debouncer::on_time(Timestamp now) {
    if (pending_ && now - raw_since_ >= window_) return accept();
    return std::nullopt;
}

std::optional<Timestamp> Debouncer::deadline() const {
    if (!pending_) return std::nullopt;
    return raw_since_ + window_;
}

}  // namespace hilgate::gpio
