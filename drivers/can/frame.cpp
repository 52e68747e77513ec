#include "drivers/can/frame.hpp"

#include <algorithm>

namespace hilgate::can {

bool same_on_wire(const CanFrame& a, const CanFrame& b) {
    if (a.id != b.id || a.extended != b.extended || a.rtr != b.rtr || a.fd != b.fd || a.error != b.error ||
        a.len != b.len || (a.fd && (a.fd_flags | kFdFrameFormat) != (b.fd_flags | kFdFrameFormat)))
        return false;
    if (a.rtr) return true;
    return std::equal(a.data.begin(), a.data.begin() + a.len, b.data.begin());
}

bool valid(const CanFrame& f) {
    if (f.id > (f.extended ? kExtendedIdMask : kStandardIdMask)) return false;
    if (f.fd) return !f.rtr && valid_fd_len(f.len);
    return f.len <= kClassicMaxLen;
}

bool matches(const CanFilter& filter, const CanFrame& frame) {
    if (filter.extended != frame.extended) return false;
    const std::uint32_t width = frame.extended ? kExtendedIdMask : kStandardIdMask;
    const std::uint32_t mask = filter.mask & width;
    return (frame.id & mask) == (filter.id & mask);
}

std::string_view to_string(CanErrc code) {
    switch (code) {
        case CanErrc::unavailable:
            return "CAN not available";
        case CanErrc::io:
            return "I/O error";
        case CanErrc::invalid_frame:
            return "invalid frame";
        case CanErrc::tx_buffer_full:
            return "transmit buffer full (ENOBUFS), frame dropped";
        case CanErrc::queue_full:
            return "receive queue full, frame dropped";
        case CanErrc::too_many_filters:
            return "too many filters";
        case CanErrc::closed:
            return "bus closed";
    }
    return "unknown CAN error";
}

}  // namespace hilgate::can
