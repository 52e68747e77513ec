#pragma once
// A CAN frame as hilgate holds it (classic CAN 2.0A/B, RTR, CAN FD, error frames), the acceptance filter, and
// the error type shared by every CanBus. Pure value types: no kernel headers, so codecs and tests build
// anywhere.
#include <array>
#include <cstdint>
#include <string_view>

namespace hilgate::can {

inline constexpr std::uint32_t kStandardIdMask = 0x7FFu;
inline constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFFu;
inline constexpr std::uint8_t kClassicMaxLen = 8;
inline constexpr std::uint8_t kFdMaxLen = 64;

// CAN FD flags (the kernel's CANFD_BRS / CANFD_ESI values, also the candump `##<flag>` nibble).
inline constexpr std::uint8_t kFdBitRateSwitch = 0x01;
inline constexpr std::uint8_t kFdErrorStateIndicator = 0x02;
inline constexpr std::uint8_t kFdFrameFormat = 0x04;  // CANFD_FDF: newer kernels mark FD frames with it

struct CanFrame {
    std::uint32_t id = 0;  // 11 or 29 bits; for an error frame the kernel's CAN_ERR_* class bits
    bool extended = false;
    bool rtr = false;
    bool fd = false;
    bool error = false;
    std::uint8_t fd_flags = 0;  // kFdBitRateSwitch | kFdErrorStateIndicator | kFdFrameFormat, FD only
    std::uint8_t len = 0;       // payload bytes: 0..8 classic (requested length for RTR), 0..64 FD
    std::array<std::uint8_t, kFdMaxLen> data{};
    std::int64_t timestamp_ns =
        0;  // capture time, CLOCK_REALTIME ns (kernel timestamp where the bus gives one)
};

// Frames compare on what travels on the wire; the capture time is not part of the frame's identity, and FDF
// is implied by `fd` (the kernel adds it on receive).
bool same_on_wire(const CanFrame& a, const CanFrame& b);

// Valid FD payload lengths are 0..8, 12, 16, 20, 24, 32, 48, 64.
constexpr bool valid_fd_len(std::uint8_t len) {
    return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 ||
           len == 64;
}
// The smallest valid FD length that holds `len` bytes (what a controller pads to).
constexpr std::uint8_t fd_len_for(std::uint8_t len) {
    constexpr std::array<std::uint8_t, 7> steps{12, 16, 20, 24, 32, 48, 64};
    if (len <= 8) return len;
    for (auto s : steps)
        if (len <= s) return s;
    return 64;
}
// A frame the transports can put on a bus: id within its width, length within its kind.
bool valid(const CanFrame& f);

// An acceptance filter: a frame passes when (frame.id & mask) == (id & mask) and its id width matches
// `extended`. An empty filter set means "accept everything" (the SocketCAN default).
struct CanFilter {
    std::uint32_t id = 0;
    std::uint32_t mask = kStandardIdMask;
    bool extended = false;
};
bool matches(const CanFilter& filter, const CanFrame& frame);

enum class CanErrc : std::uint8_t {
    unavailable,     // the kernel has no CAN (socket(AF_CAN) fails) or the interface does not exist
    io,              // a system call failed; see os_errno
    invalid_frame,   // id or length out of range for the frame kind, or FD on a classic-only bus
    tx_buffer_full,  // ENOBUFS persisted past the retry budget: the frame was dropped (and counted)
    queue_full,      // loopback: the receiver's queue overflowed (counted on the receiver)
    too_many_filters,
    closed,
};
struct CanError {
    CanErrc code = CanErrc::io;
    int os_errno = 0;
};
std::string_view to_string(CanErrc code);

}  // namespace hilgate::can
