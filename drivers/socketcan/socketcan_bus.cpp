#include "drivers/socketcan/socketcan_bus.hpp"

#include <fcntl.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <linux/errqueue.h>
#include <linux/net_tstamp.h>
#include <net/if.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <thread>
#include <vector>

namespace hilgate::can {

// The pure layer repeats these kernel constants; this is where they are checked.
static_assert(err::kFlag == CAN_ERR_FLAG && err::kBusOff == CAN_ERR_BUSOFF &&
              err::kRestarted == CAN_ERR_RESTARTED);
static_assert(err::kController == CAN_ERR_CRTL && err::kProtocol == CAN_ERR_PROT &&
              err::kNoAck == CAN_ERR_ACK);
static_assert(err::kCrtlRxPassive == CAN_ERR_CRTL_RX_PASSIVE &&
              err::kCrtlTxPassive == CAN_ERR_CRTL_TX_PASSIVE);
static_assert(err::kCrtlRxWarning == CAN_ERR_CRTL_RX_WARNING && err::kCrtlActive == CAN_ERR_CRTL_ACTIVE);
static_assert(kFdBitRateSwitch == CANFD_BRS && kFdErrorStateIndicator == CANFD_ESI);

namespace {
tl::unexpected<CanError> os_error(CanErrc code = CanErrc::io) {
    return tl::unexpected(CanError{code, errno});
}

int set_int(int fd, int level, int name, int value) {
    return ::setsockopt(fd, level, name, &value, sizeof value);
}

// SO_RCVBUF is capped at net.core.rmem_max; SO_RCVBUFFORCE (CAP_NET_ADMIN) is not. Returns what was granted.
int set_receive_buffer(int fd, int bytes) {
    if (bytes > 0 && set_int(fd, SOL_SOCKET, SO_RCVBUFFORCE, bytes) < 0)
        set_int(fd, SOL_SOCKET, SO_RCVBUF, bytes);
    int granted = 0;
    socklen_t size = sizeof granted;
    ::getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &granted, &size);
    return granted;
}

std::int64_t to_ns(const timespec& t) {
    return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

void to_kernel(const CanFrame& f, canfd_frame& k) {
    std::memset(&k, 0, sizeof k);
    k.can_id = f.error ? ((f.id & CAN_ERR_MASK) | CAN_ERR_FLAG)
                       : (f.extended ? (f.id & CAN_EFF_MASK) | CAN_EFF_FLAG : f.id & CAN_SFF_MASK);
    if (f.rtr) k.can_id |= CAN_RTR_FLAG;
    k.len = f.len;
    if (f.fd) k.flags = f.fd_flags;
    if (!f.rtr) std::memcpy(k.data, f.data.data(), std::min<std::size_t>(f.len, CANFD_MAX_DLEN));
}
}  // namespace

bool kernel_has_can() {
    const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) return false;
    ::close(fd);
    return true;
}

tl::expected<std::unique_ptr<SocketCanBus>, CanError> SocketCanBus::open(const std::string& interface,
                                                                         SocketCanSettings settings) {
    const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0)
        return os_error(errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT ? CanErrc::unavailable
                                                                          : CanErrc::io);
    auto fail = [fd](CanErrc code = CanErrc::io) {
        const int e = errno;
        ::close(fd);
        return tl::unexpected(CanError{code, e});
    };
    const unsigned index = ::if_nametoindex(interface.c_str());
    if (index == 0) return fail(CanErrc::unavailable);
    const can_err_mask_t err_mask = CAN_ERR_MASK;
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) return fail();
    if (set_int(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, settings.receive_own) < 0) return fail();
    if (set_int(fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, settings.loopback) < 0) return fail();
    const bool fd_enabled = settings.fd && set_int(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, 1) == 0;
    const int receive_buffer = set_receive_buffer(fd, settings.receive_buffer_bytes);
    const int stamping = SOF_TIMESTAMPING_RX_HARDWARE | SOF_TIMESTAMPING_RAW_HARDWARE |
                         SOF_TIMESTAMPING_RX_SOFTWARE | SOF_TIMESTAMPING_SOFTWARE;
    if (set_int(fd, SOL_SOCKET, SO_TIMESTAMPING, stamping) < 0 &&
        set_int(fd, SOL_SOCKET, SO_TIMESTAMPNS, 1) < 0)
        return fail();
    set_int(fd, SOL_SOCKET, SO_RXQ_OVFL, 1);  // kernel drop count on every frame: nothing lost silently
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(index);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) return fail();
    return std::unique_ptr<SocketCanBus>(
        new SocketCanBus(fd, interface, settings, fd_enabled, receive_buffer));
}

SocketCanBus::SocketCanBus(int fd, std::string interface, SocketCanSettings settings, bool fd_enabled,
                           int receive_buffer_bytes)
    : fd_(fd),
      interface_(std::move(interface)),
      settings_(settings),
      fd_enabled_(fd_enabled),
      receive_buffer_bytes_(receive_buffer_bytes) {
    for (std::size_t i = 0; i < kBatch; ++i) {
        iov_[i] = iovec{&frames_[i], sizeof(canfd_frame)};
        msgs_[i].msg_hdr.msg_iov = &iov_[i];
        msgs_[i].msg_hdr.msg_iovlen = 1;
    }
}

SocketCanBus::~SocketCanBus() {
    ::close(fd_);
}

tl::expected<bool, CanError> SocketCanBus::fill_batch() {
    for (std::size_t i = 0; i < kBatch; ++i) {
        msgs_[i].msg_hdr.msg_control = control_[i].data();
        msgs_[i].msg_hdr.msg_controllen = kControlBytes;
        msgs_[i].msg_hdr.msg_flags = 0;
    }
    const int n = ::recvmmsg(fd_, msgs_.data(), kBatch, MSG_DONTWAIT, nullptr);
    if (n < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return false;
        return os_error(errno == ENETDOWN || errno == ENODEV ? CanErrc::closed : CanErrc::io);
    }
    batch_size_ = static_cast<std::size_t>(n);
    batch_next_ = 0;
    if (n > 0) ++counters_.rx_batches;
    return n > 0;
}

bool SocketCanBus::convert(std::size_t i, CanFrame& out) {
    const canfd_frame& k = frames_[i];
    const msghdr& h = msgs_[i].msg_hdr;
    out = CanFrame{};
    for (cmsghdr* c = CMSG_FIRSTHDR(&h); c; c = CMSG_NXTHDR(const_cast<msghdr*>(&h), c)) {
        if (c->cmsg_level != SOL_SOCKET) continue;
        if (c->cmsg_type == SO_TIMESTAMPING) {
            scm_timestamping ts;
            std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
            const bool hw = ts.ts[2].tv_sec != 0 || ts.ts[2].tv_nsec != 0;
            out.timestamp_ns = to_ns(hw ? ts.ts[2] : ts.ts[0]);
            ++(hw ? counters_.rx_hw_timestamps : counters_.rx_sw_timestamps);
        } else if (c->cmsg_type == SO_TIMESTAMPNS) {
            timespec ts;
            std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
            out.timestamp_ns = to_ns(ts);
            ++counters_.rx_sw_timestamps;
        } else if (c->cmsg_type == SO_RXQ_OVFL) {
            std::uint32_t drops;
            std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
            counters_.rx_dropped +=
                static_cast<std::uint32_t>(drops - kernel_drops_);  // wraps like the kernel's
            kernel_drops_ = drops;
        }
    }
    out.fd = msgs_[i].msg_len == CANFD_MTU;
    out.fd_flags = out.fd ? static_cast<std::uint8_t>(k.flags & 0x0F) : 0;
    out.error = (k.can_id & CAN_ERR_FLAG) != 0;
    out.extended = !out.error && (k.can_id & CAN_EFF_FLAG) != 0;
    out.rtr = (k.can_id & CAN_RTR_FLAG) != 0;
    out.id =
        out.error ? (k.can_id & CAN_ERR_MASK) : (k.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK));
    out.len = std::min<std::uint8_t>(k.len, out.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN);
    std::memcpy(out.data.data(), k.data, out.len);
    if (!out.error) {
        ++counters_.rx_frames;
        return true;
    }
    apply_error_frame(out, state_, counters_.errors);
    return settings_.deliver_error_frames;
}

tl::expected<bool, CanError> SocketCanBus::receive(CanFrame& out) {
    for (;;) {
        while (batch_next_ < batch_size_)
            if (convert(batch_next_++, out)) return true;
        auto more = fill_batch();
        if (!more || !*more) return more;
    }
}

tl::expected<void, CanError> SocketCanBus::send(const CanFrame& frame) {
    return send_until(frame, std::chrono::steady_clock::now() + settings_.tx_retry_budget);
}

tl::expected<void, CanError> SocketCanBus::send_until(const CanFrame& frame,
                                                      std::chrono::steady_clock::time_point deadline) {
    if ((!frame.error && !valid(frame)) || (frame.fd && !fd_enabled_))
        return tl::unexpected(CanError{CanErrc::invalid_frame, 0});
    canfd_frame k;
    to_kernel(frame, k);
    const std::size_t size = frame.fd ? CANFD_MTU : CAN_MTU;
    for (;;) {
        const ssize_t n = ::write(fd_, &k, size);
        if (n == static_cast<ssize_t>(size)) {
            ++counters_.tx_frames;
            return {};
        }
        if (n >= 0) return tl::unexpected(CanError{CanErrc::io, EIO});
        if (errno == EINTR) continue;
        if (errno != ENOBUFS && errno != EAGAIN) {
            ++counters_.tx_dropped;
            return os_error(errno == EINVAL ? CanErrc::invalid_frame : CanErrc::io);
        }
        // The qdisc is full; POLLOUT does not signal when it drains, so wait a frame time and retry.
        if (std::chrono::steady_clock::now() >= deadline) {
            ++counters_.tx_dropped;
            return tl::unexpected(CanError{CanErrc::tx_buffer_full, ENOBUFS});
        }
        ++counters_.tx_enobufs_retries;
        std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
}

tl::expected<std::size_t, CanError> SocketCanBus::send_batch(std::span<const CanFrame> frames,
                                                             std::chrono::steady_clock::time_point deadline) {
    for (const auto& f : frames)
        if ((!f.error && !valid(f)) || (f.fd && !fd_enabled_))
            return tl::unexpected(CanError{CanErrc::invalid_frame, 0});
    std::size_t done = 0;
    while (done < frames.size()) {
        const std::size_t n = std::min(kBatch, frames.size() - done);
        for (std::size_t i = 0; i < n; ++i) {
            const CanFrame& f = frames[done + i];
            to_kernel(f, tx_frames_[i]);
            tx_iov_[i] = iovec{&tx_frames_[i], f.fd ? CANFD_MTU : CAN_MTU};
            tx_msgs_[i] = mmsghdr{};
            tx_msgs_[i].msg_hdr.msg_iov = &tx_iov_[i];
            tx_msgs_[i].msg_hdr.msg_iovlen = 1;
        }
        const int sent = ::sendmmsg(fd_, tx_msgs_.data(), static_cast<unsigned>(n), 0);
        if (sent > 0) {
            done += static_cast<std::size_t>(sent);
            counters_.tx_frames += static_cast<std::uint64_t>(sent);
            continue;
        }
        if (sent < 0 && errno == EINTR) continue;
        const bool full = sent == 0 || errno == ENOBUFS || errno == EAGAIN;
        if (!full || std::chrono::steady_clock::now() >= deadline) {
            const int e = full ? ENOBUFS : errno;
            counters_.tx_dropped += frames.size() - done;
            return tl::unexpected(CanError{full ? CanErrc::tx_buffer_full : CanErrc::io, e});
        }
        ++counters_.tx_enobufs_retries;  // the qdisc is full: wait a frame time, as send_until does
        std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    return done;
}

tl::expected<void, CanError> SocketCanBus::set_filters(std::span<const CanFilter> filters) {
    std::vector<can_filter> k;
    if (filters.empty()) k.push_back(can_filter{0, 0});  // accept all
    for (const auto& f : filters) {
        const std::uint32_t width = f.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
        k.push_back(
            can_filter{(f.id & width) | (f.extended ? CAN_EFF_FLAG : 0u), (f.mask & width) | CAN_EFF_FLAG});
    }
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, k.data(),
                     static_cast<socklen_t>(k.size() * sizeof(can_filter))) < 0)
        return os_error(errno == EINVAL ? CanErrc::too_many_filters : CanErrc::io);
    return {};
}

}  // namespace hilgate::can
