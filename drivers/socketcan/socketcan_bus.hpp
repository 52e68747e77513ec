#pragma once
// A CanBus on a Linux SocketCAN raw socket: classic CAN and CAN FD, per-id filters, error frames decoded into
// bus state and counters, kernel receive timestamps (SO_TIMESTAMPING: the controller's when it stamps, else
// the kernel's), non-blocking, batched receive (recvmmsg) and transmit with ENOBUFS retried within a budget
// and counted. No allocation per frame: the batch buffers are members.
#include <array>
#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

#include <linux/can.h>
#include <sys/socket.h>

#include "drivers/can/bus.hpp"

namespace hilgate::can {

// True when this kernel offers SocketCAN (socket(AF_CAN) works); callers fall back to LoopbackBus otherwise.
bool kernel_has_can();

struct SocketCanSettings {
    bool fd = true;            // accept and send CAN FD frames (needs an FD-capable interface to send)
    bool receive_own = false;  // frames this socket sent come back to it
    bool deliver_error_frames = false;  // error frames are returned by receive() as well as counted
    bool loopback = true;               // other sockets on this host see what we send (candump does)
    // Socket receive queue, 0 = kernel default (net.core.rmem_default, ~200 frames). Raise it for bursty or
    // many buses: as root SO_RCVBUFFORCE gets it past net.core.rmem_max, else SO_RCVBUF is capped there.
    // What the queue still drops is counted (SO_RXQ_OVFL -> counters().rx_dropped).
    int receive_buffer_bytes = 0;
    std::chrono::microseconds tx_retry_budget{
        2000};  // how long ENOBUFS is retried before the frame is dropped
};

class SocketCanBus final : public CanBus {
  public:
    static tl::expected<std::unique_ptr<SocketCanBus>, CanError> open(const std::string& interface,
                                                                      SocketCanSettings settings = {});
    ~SocketCanBus() override;
    SocketCanBus(const SocketCanBus&) = delete;
    SocketCanBus& operator=(const SocketCanBus&) = delete;

    int fd() const override { return fd_; }
    tl::expected<bool, CanError> receive(CanFrame& out) override;
    // Retries ENOBUFS until now + tx_retry_budget.
    tl::expected<void, CanError> send(const CanFrame& frame) override;
    tl::expected<void, CanError> send_until(const CanFrame& frame,
                                            std::chrono::steady_clock::time_point deadline);
    // Sends frames in order, one sendmmsg per kBatch (a forwarder's whole receive batch in one system call);
    // ENOBUFS is retried until the deadline. Returns how many the kernel took; the rest count as tx_dropped.
    // Nothing is sent when a frame is invalid.
    tl::expected<std::size_t, CanError> send_batch(std::span<const CanFrame> frames,
                                                   std::chrono::steady_clock::time_point deadline);
    tl::expected<void, CanError> set_filters(std::span<const CanFilter> filters) override;
    const CanCounters& counters() const override { return counters_; }
    BusState state() const override { return state_; }
    const std::string& interface() const { return interface_; }
    bool fd_enabled() const { return fd_enabled_; }
    // The receive queue the kernel granted (its SO_RCVBUF readback, which counts overhead: twice the
    // request).
    int receive_buffer_bytes() const { return receive_buffer_bytes_; }

    static constexpr std::size_t kBatch = 32;

  private:
    SocketCanBus(int fd, std::string interface, SocketCanSettings settings, bool fd_enabled,
                 int receive_buffer_bytes);
    tl::expected<bool, CanError> fill_batch();
    bool convert(std::size_t i, CanFrame& out);  // false for an error frame that is not delivered

    int fd_ = -1;
    std::string interface_;
    SocketCanSettings settings_;
    bool fd_enabled_ = false;
    int receive_buffer_bytes_ = 0;
    CanCounters counters_;
    BusState state_ = BusState::error_active;
    std::uint32_t kernel_drops_ = 0;  // last SO_RXQ_OVFL value (cumulative in the kernel)

    static constexpr std::size_t kControlBytes = 128;  // SCM_TIMESTAMPING + SO_RXQ_OVFL with headroom
    std::array<canfd_frame, kBatch> frames_{};
    std::array<iovec, kBatch> iov_{};
    std::array<mmsghdr, kBatch> msgs_{};
    alignas(cmsghdr) std::array<std::array<char, kControlBytes>, kBatch> control_{};
    std::size_t batch_size_ = 0, batch_next_ = 0;
    std::array<canfd_frame, kBatch> tx_frames_{};
    std::array<iovec, kBatch> tx_iov_{};
    std::array<mmsghdr, kBatch> tx_msgs_{};
};

}  // namespace hilgate::can
