#pragma once
// Bounded single-producer single-consumer ring: a worker thread pushes, the bridge's loop pops. No allocation
// after construction; a push into a full ring fails and the caller counts the drop.
#include <atomic>
#include <cstddef>
#include <optional>
#include <vector>

namespace hilgate::modbus {

template <class T>
class SpscQueue {
  public:
    explicit SpscQueue(std::size_t capacity) : slots_(capacity + 1) {}

    bool push(const T& item) {
        const std::size_t head = head_.load(std::memory_order_relaxed);
        const std::size_t next = (head + 1) % slots_.size();
        if (next == tail_.load(std::memory_order_acquire)) return false;
        slots_[head] = item;
        head_.store(next, std::memory_order_release);
        return true;
    }
    std::optional<T> pop() {
        const std::size_t tail = tail_.load(std::memory_order_relaxed);
        if (tail == head_.load(std::memory_order_acquire)) return std::nullopt;
        T item = slots_[tail];
        tail_.store((tail + 1) % slots_.size(), std::memory_order_release);
        return item;
    }
    std::size_t capacity() const { return slots_.size() - 1; }

  private:
    std::vector<T> slots_;
    alignas(64) std::atomic<std::size_t> head_{0};
    alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace hilgate::modbus
