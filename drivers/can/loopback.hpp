#pragma once
// An in-process CAN bus: every LoopbackBus opened with the same name is one node on one shared bus, and a
// frame sent by one is delivered to all the others (and to itself with receive_own), like vcan. Each endpoint
// has an eventfd so it sits in an epoll loop exactly like a SocketCAN socket. For unit tests and for machines
// without CAN (the demo falls back to it). Thread-safe; the queue is allocated once at open.
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/can/bus.hpp"

namespace hilgate::can {

struct LoopbackSettings {
    std::size_t queue_capacity = 1024;  // frames waiting for receive(); an overflow drops and counts
    bool receive_own = false;
    bool deliver_error_frames = false;
};

class LoopbackBus final : public CanBus {
  public:
    static tl::expected<std::unique_ptr<LoopbackBus>, CanError> open(std::string_view bus_name,
                                                                     LoopbackSettings settings = {});
    ~LoopbackBus() override;
    LoopbackBus(const LoopbackBus&) = delete;
    LoopbackBus& operator=(const LoopbackBus&) = delete;

    int fd() const override { return event_fd_; }
    tl::expected<bool, CanError> receive(CanFrame& out) override;
    // Error frames (frame.error) are delivered too, so tests can drive the bus-state machine.
    tl::expected<void, CanError> send(const CanFrame& frame) override;
    tl::expected<void, CanError> set_filters(std::span<const CanFilter> filters) override;
    const CanCounters& counters() const override { return counters_; }
    BusState state() const override { return state_; }
    const std::string& name() const;

    struct Shared;  // the bus all endpoints of one name share

  private:
    LoopbackBus(std::shared_ptr<Shared> bus, LoopbackSettings settings, int event_fd);
    void deliver(const CanFrame& frame);  // called with the bus lock held

    std::shared_ptr<Shared> bus_;
    LoopbackSettings settings_;
    int event_fd_ = -1;
    mutable std::mutex mutex_;  // guards the queue, filters and counters
    std::vector<CanFrame> queue_;
    std::size_t head_ = 0, size_ = 0;
    std::vector<CanFilter> filters_;
    CanCounters counters_;
    BusState state_ = BusState::error_active;
};

}  // namespace hilgate::can
