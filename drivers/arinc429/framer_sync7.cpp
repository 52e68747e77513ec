#include "drivers/arinc429/framer_sync7.hpp"

namespace hilgate::a429 {

namespace {
// a1 is the most significant of the 35 payload bits; in a wire-order word a1 is bit 0, so reverse.
constexpr std::uint32_t reverse32(std::uint32_t v) {
    v = (v >> 1 & 0x55555555u) | (v & 0x55555555u) << 1;
    v = (v >> 2 & 0x33333333u) | (v & 0x33333333u) << 2;
    v = (v >> 4 & 0x0F0F0F0Fu) | (v & 0x0F0F0F0Fu) << 4;
    v = (v >> 8 & 0x00FF00FFu) | (v & 0x00FF00FFu) << 8;
    return v >> 16 | v << 16;
}
}  // namespace

void Sync7Framer::feed(std::span<const std::byte> bytes, WordSink& sink) {
    for (const std::byte raw : bytes) {
        const auto b = static_cast<std::uint8_t>(raw);
        if (b & 0x80u) {
            if (have_ != 0) {  // a new sync inside a frame: the old one was cut short
                ++counters_.framing_errors;
                counters_.garbage_bytes += have_;
            }
            bits_ = b & 0x7Fu;
            have_ = 1;
            continue;
        }
        if (have_ == 0) {
            ++counters_.garbage_bytes;
            continue;
        }
        bits_ = bits_ << 7 | b;
        if (++have_ == kFrameBytes) {
            have_ = 0;
            deliver(sink, reverse32(static_cast<std::uint32_t>(bits_ >> 3)), 0, std::nullopt);
        }
    }
}

void Sync7Framer::gap() {
    if (have_ == 0) return;
    ++counters_.framing_errors;
    counters_.garbage_bytes += have_;
    have_ = 0;
}

std::size_t Sync7Framer::encode(const ReceivedWord& word, std::span<std::byte> out) const {
    if (out.size() < kFrameBytes || word.channel != 0) return 0;
    const std::uint64_t bits = std::uint64_t{reverse32(to_link(word.word))} << 3;
    for (std::size_t i = 0; i < kFrameBytes; ++i)
        out[i] = static_cast<std::byte>((bits >> (7 * (kFrameBytes - 1 - i))) & 0x7Fu);
    out[0] |= std::byte{0x80};
    return kFrameBytes;
}

}  // namespace hilgate::a429
