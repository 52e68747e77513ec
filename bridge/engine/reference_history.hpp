#pragma once
// The last model steps' references of one parameter, so a sample is compared with the reference at its
// capture time rather than at the time it happened to be read (a word read one model step late would
// otherwise show the reference's motion over that step as a residual). Fixed size, allocated once.
#include <array>
#include <cmath>
#include <cstddef>

#include "bridge/engine/channel.hpp"

namespace hilgate::engine {

class ReferenceHistory {
public:
    static constexpr std::size_t kSize = 64;

    void push(double t_s, const ReferenceValue& r) {
        head_ = (head_ + 1) % kSize;
        entries_[head_] = {t_s, r};
        if (size_ < kSize) ++size_;
    }

    // Linear interpolation between the steps around t_s; the oldest / newest outside the window. `circular`
    // interpolates angles in degrees across the 0/360 wrap.
    ReferenceValue at(double t_s, bool circular) const {
        if (size_ == 0) return {0, 0, false};
        const Entry* newer = &entries_[head_];
        if (t_s >= newer->t_s) return newer->ref;
        for (std::size_t i = 1; i < size_; ++i) {
            const Entry* older = &entries_[(head_ + kSize - i) % kSize];
            if (older->t_s <= t_s) {
                const double f = (t_s - older->t_s) / (newer->t_s - older->t_s);
                double delta = newer->ref.expected - older->ref.expected;
                if (circular) delta -= 360.0 * std::floor((delta + 180.0) / 360.0);
                return {older->ref.expected + f * delta, older->ref.sigma + f * (newer->ref.sigma - older->ref.sigma),
                        older->ref.available && newer->ref.available};
            }
            newer = older;
        }
        return newer->ref;
    }

private:
    struct Entry {
        double t_s = 0;
        ReferenceValue ref;
    };
    std::array<Entry, kSize> entries_{};
    std::size_t head_ = kSize - 1, size_ = 0;
};

}  // namespace hilgate::engine
