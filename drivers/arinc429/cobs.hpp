#pragma once
// Consistent Overhead Byte Stuffing (Cheshire & Baker 1999) for short records: removes every 0x00 from a
// record so 0x00 can delimit frames. Pure, no allocation; callers own the buffers.
#include <cstddef>
#include <cstdint>
#include <span>

namespace hilgate::a429::cobs {

// Bytes needed to stuff `n` bytes (one code byte per started 254-byte block), without the delimiter.
constexpr std::size_t encoded_size(std::size_t n) {
    return n + n / 254 + 1;
}

// Stuffs `in` into `out` (no delimiter); returns the bytes written, 0 if `out` is too small.
std::size_t encode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out);

// Unstuffs one frame (delimiter removed) into `out`; returns the bytes written, or 0 when the frame is
// malformed (a zero inside, a code pointing past the end) or does not fit.
std::size_t decode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out);

}  // namespace hilgate::a429::cobs
