#pragma once
// The one interface every CAN transport implements (SocketCAN, the in-process loopback). It is shaped for one
// epoll event loop: fd() becomes readable when receive() has something; receive() never blocks.
#include <cstdint>
#include <span>
#include <tl/expected.hpp>

#include "drivers/can/error_frame.hpp"
#include "drivers/can/frame.hpp"

namespace hilgate::can {

// Everything a bus saw or dropped, so nothing is lost silently.
struct CanCounters {
    std::uint64_t rx_frames = 0;           // data/RTR frames delivered by receive()
    std::uint64_t tx_frames = 0;           // frames accepted by the kernel / loopback
    std::uint64_t rx_dropped = 0;          // frames the kernel or loopback queue dropped before we read them
    std::uint64_t rx_batches = 0;          // receive system calls that returned at least one frame
    std::uint64_t tx_enobufs_retries = 0;  // ENOBUFS answers that were retried
    std::uint64_t tx_dropped = 0;          // frames given up after the retry budget
    std::uint64_t rx_hw_timestamps = 0;    // frames stamped by the controller (else by the kernel)
    std::uint64_t rx_sw_timestamps = 0;
    ErrorCounters errors;  // error frames by class, bus state transitions
};

class CanBus {
  public:
    virtual ~CanBus() = default;
    // Readable when a frame may be waiting; register it with EPOLLIN.
    virtual int fd() const = 0;
    // One frame into `out`; false when nothing is waiting now. Error frames update counters() and state() and
    // are not returned unless the transport was asked to deliver them.
    virtual tl::expected<bool, CanError> receive(CanFrame& out) = 0;
    virtual tl::expected<void, CanError> send(const CanFrame& frame) = 0;
    // Replaces the acceptance filters; an empty span accepts everything.
    virtual tl::expected<void, CanError> set_filters(std::span<const CanFilter> filters) = 0;
    virtual const CanCounters& counters() const = 0;
    virtual BusState state() const = 0;
};

}  // namespace hilgate::can
