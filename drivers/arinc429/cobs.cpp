#include "drivers/arinc429/cobs.hpp"

namespace hilgate::a429::cobs {

std::size_t encode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
    if (out.size() < encoded_size(in.size())) return 0;
    std::size_t code_at = 0;  // where the current block's code byte goes
    std::size_t o = 1;
    std::uint8_t code = 1;
    for (const std::uint8_t b : in) {
        if (b != 0) {
            out[o++] = b;
            ++code;
        }
        if (b == 0 || code == 0xFF) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
        }
    }
    out[code_at] = code;
    return o;
}

std::size_t decode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
    std::size_t i = 0;
    std::size_t o = 0;
    while (i < in.size()) {
        const std::uint8_t code = in[i++];
        if (code == 0) return 0;
        const std::size_t run = code - 1u;
        if (i + run > in.size() || o + run > out.size()) return 0;
        for (std::size_t k = 0; k < run; ++k) {
            if (in[i + k] == 0) return 0;
            out[o + k] = in[i + k];
        }
        i += run;
        o += run;
        // A block shorter than 254 stands for a zero, except at the very end of the frame.
        if (code != 0xFF && i < in.size()) {
            if (o >= out.size()) return 0;
            out[o++] = 0;
        }
    }
    return o;
}

}  // namespace hilgate::a429::cobs
