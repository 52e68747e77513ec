#pragma once
// Raw frames between their bus types and the fixed-size FrameRecord the recorder stores (observer.hpp has the
// field meanings). Pure and allocation-free: ports may call these on the frame path.
#include <algorithm>
#include <cstdint>
#include <cstring>

#include "bridge/engine/observer.hpp"
#include "drivers/arinc429/word.hpp"
#include "drivers/can/frame.hpp"

namespace hilgate::record {

inline constexpr std::uint32_t kFrameExtended = 0x8000'0000u;  // FrameRecord::id bit 31 on CAN frames
inline constexpr std::uint8_t kFrameFd = 1, kFrameBrs = 2, kFrameRemote = 4, kFrameError = 8;

inline engine::FrameRecord frame_record_of(const can::CanFrame& f, std::uint16_t bus, engine::FrameDirection dir,
                                           double t_capture_s) {
    engine::FrameRecord r{};
    r.bus = bus;
    r.kind = engine::FrameKind::can_frame;
    r.direction = dir;
    r.id = f.id | (f.extended ? kFrameExtended : 0);
    r.flags = static_cast<std::uint8_t>((f.fd ? kFrameFd : 0) | ((f.fd_flags & can::kFdBitRateSwitch) ? kFrameBrs : 0) |
                                        (f.rtr ? kFrameRemote : 0) | (f.error ? kFrameError : 0));
    r.len = std::min<std::uint8_t>(f.len, can::kFdMaxLen);
    if (!f.rtr) std::memcpy(r.data, f.data.data(), r.len);
    r.t_capture_s = t_capture_s;
    r.t_capture_ns = f.timestamp_ns;
    return r;
}

inline can::CanFrame can_frame_of(const engine::FrameRecord& r) {
    can::CanFrame f;
    f.extended = (r.id & kFrameExtended) != 0;
    f.id = r.id & (f.extended ? can::kExtendedIdMask : ~kFrameExtended);
    f.fd = (r.flags & kFrameFd) != 0;
    f.fd_flags = (r.flags & kFrameBrs) ? can::kFdBitRateSwitch : 0;
    f.rtr = (r.flags & kFrameRemote) != 0;
    f.error = (r.flags & kFrameError) != 0;
    f.len = std::min<std::uint8_t>(r.len, can::kFdMaxLen);
    if (!f.rtr) std::memcpy(f.data.data(), r.data, f.len);
    f.timestamp_ns = r.t_capture_ns;
    return f;
}

// An ARINC-429 word as received (wire order: bit 0 is ARINC bit 1), `channel` of the converter.
inline engine::FrameRecord frame_record_of_word(std::uint32_t word, std::uint8_t channel, std::uint16_t bus,
                                                engine::FrameDirection dir, double t_capture_s,
                                                std::int64_t t_capture_ns) {
    engine::FrameRecord r{};
    r.bus = bus;
    r.kind = engine::FrameKind::a429_word;
    r.direction = dir;
    r.len = 4;
    r.flags = channel;
    for (int i = 0; i < 4; ++i) r.data[i] = static_cast<std::uint8_t>(word >> (8 * i));
    r.id = a429::label_of(word);
    r.t_capture_s = t_capture_s;
    r.t_capture_ns = t_capture_ns;
    return r;
}

inline std::uint32_t word_of(const engine::FrameRecord& r) {
    std::uint32_t w = 0;
    for (int i = 0; i < 4; ++i) w |= static_cast<std::uint32_t>(r.data[i]) << (8 * i);
    return w;
}

}  // namespace hilgate::record
