#pragma once
// A bounded single-producer single-consumer queue, preallocated: the frame path pushes (a copy and a release
// store, never a lock or an allocation), the recorder's writer thread pops. A full ring refuses the push; the
// caller counts it.
#include <atomic>
#include <cstddef>
#include <new>
#include <vector>

namespace hilgate::record {

template <typename T>
class SpscRing {
  public:
    // Capacity is rounded up to a power of two.
    explicit SpscRing(std::size_t capacity) : slots_(round_up(capacity)), mask_(slots_.size() - 1) {}

    bool push(const T& v) {
        const std::size_t head = head_.load(std::memory_order_relaxed);
        if (head - cached_tail_ > mask_) {
            cached_tail_ = tail_.load(std::memory_order_acquire);
            if (head - cached_tail_ > mask_) return false;
        }
        slots_[head & mask_] = v;
        head_.store(head + 1, std::memory_order_release);
        return true;
    }

    // Pops up to `max` items into `f(const T&)`; returns how many.
    template <typename F>
    std::size_t drain(std::size_t max, F&& f) {
        const std::size_t tail = tail_.load(std::memory_order_relaxed);
        const std::size_t head = head_.load(std::memory_order_acquire);
        const std::size_t n = std::min(head - tail, max);
        for (std::size_t i = 0; i < n; ++i) f(slots_[(tail + i) & mask_]);
        tail_.store(tail + n, std::memory_order_release);
        return n;
    }

    // Approximate from either side; exact when the other side is idle.
    std::size_t size() const {
        return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
    }
    std::size_t capacity() const { return slots_.size(); }

  private:
    static std::size_t round_up(std::size_t n) {
        std::size_t p = 1;
        while (p < n) p <<= 1;
        return p;
    }
    std::vector<T> slots_;
    std::size_t mask_;
    alignas(64) std::atomic<std::size_t> head_{0};
    std::size_t cached_tail_ = 0;  // producer's view of tail_, refreshed only when the ring looks full
    alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace hilgate::record
