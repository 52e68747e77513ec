#pragma once
// The raw frames of a record, packed: one `frame_blocks` row holds the frames of one writer batch back to
// back, so 50,000 frames/s cost the writer a memcpy each instead of an SQLite row each. Each frame is a
// 26-byte little-endian header, then `len` data bytes:
//   u16 bus, u8 kind, u8 direction, u8 flags, u8 len, u32 id, f64 t_capture_s, i64 t_capture_ns
// (field meanings as in engine::FrameRecord). Pure and allocation-free once the block has its capacity.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "bridge/engine/frame_record.hpp"

namespace hilgate::record {

inline constexpr std::size_t kFrameHeaderBytes = 26;
inline constexpr std::size_t kMaxFrameBytes = kFrameHeaderBytes + sizeof(engine::FrameRecord::data);

namespace detail {
template <typename T>
void put_le(std::uint8_t*& p, T v) {
    for (std::size_t i = 0; i < sizeof v; ++i)
        *p++ = static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i));
}
template <typename T>
T get_le(const std::uint8_t*& p) {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(*p++) << (8 * i);
    return static_cast<T>(v);
}
}  // namespace detail

// Appends one frame; `block` should hold capacity for a batch (kMaxFrameBytes per frame) to stay off the
// heap.
inline void append_frame(std::vector<std::uint8_t>& block, const engine::FrameRecord& f) {
    const std::uint8_t len = std::min<std::uint8_t>(f.len, sizeof f.data);
    const std::size_t at = block.size();
    block.resize(at + kFrameHeaderBytes + len);
    std::uint8_t* p = block.data() + at;
    detail::put_le(p, f.bus);
    detail::put_le(p, static_cast<std::uint8_t>(f.kind));
    detail::put_le(p, static_cast<std::uint8_t>(f.direction));
    detail::put_le(p, f.flags);
    detail::put_le(p, len);
    detail::put_le(p, f.id);
    detail::put_le(p, std::bit_cast<std::uint64_t>(f.t_capture_s));
    detail::put_le(p, static_cast<std::uint64_t>(f.t_capture_ns));
    std::memcpy(p, f.data, len);
}

// Calls `f(const engine::FrameRecord&)` for each frame of a block, in order. Returns false when the block is
// malformed (a truncated frame, an unknown kind or direction); the frames before it were delivered.
template <typename F>
bool for_each_frame(std::span<const std::uint8_t> block, F&& f) {
    const std::uint8_t* p = block.data();
    const std::uint8_t* const end = p + block.size();
    while (p != end) {
        if (static_cast<std::size_t>(end - p) < kFrameHeaderBytes) return false;
        engine::FrameRecord r{};
        r.bus = detail::get_le<std::uint16_t>(p);
        const auto kind = detail::get_le<std::uint8_t>(p);
        const auto direction = detail::get_le<std::uint8_t>(p);
        if (kind > 1 || direction > 1) return false;
        r.kind = static_cast<engine::FrameKind>(kind);
        r.direction = static_cast<engine::FrameDirection>(direction);
        r.flags = detail::get_le<std::uint8_t>(p);
        r.len = detail::get_le<std::uint8_t>(p);
        r.id = detail::get_le<std::uint32_t>(p);
        r.t_capture_s = std::bit_cast<double>(detail::get_le<std::uint64_t>(p));
        r.t_capture_ns = static_cast<std::int64_t>(detail::get_le<std::uint64_t>(p));
        if (r.len > sizeof r.data || static_cast<std::size_t>(end - p) < r.len) return false;
        std::memcpy(r.data, p, r.len);
        p += r.len;
        f(static_cast<const engine::FrameRecord&>(r));
    }
    return true;
}

}  // namespace hilgate::record
