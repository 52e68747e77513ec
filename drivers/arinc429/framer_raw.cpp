#include "drivers/arinc429/framer_raw.hpp"

namespace hilgate::a429 {

void RawWordFramer::feed(std::span<const std::byte> bytes, WordSink& sink) {
    const bool little = options_.byte_order == ByteOrder::little;
    for (const std::byte raw : bytes) {
        bytes_[have_++] = static_cast<std::uint8_t>(raw);
        if (have_ < kFrameBytes) continue;
        have_ = 0;
        Word w = 0;
        for (std::size_t i = 0; i < kFrameBytes; ++i)
            w |= Word{bytes_[i]} << (8 * (little ? i : kFrameBytes - 1 - i));
        deliver(sink, w, 0, std::nullopt);
    }
}

void RawWordFramer::gap() {
    if (have_ == 0) return;
    ++counters_.framing_errors;
    counters_.garbage_bytes += have_;
    have_ = 0;
}

std::size_t RawWordFramer::encode(const ReceivedWord& word, std::span<std::byte> out) const {
    if (out.size() < kFrameBytes || word.channel != 0) return 0;
    const bool little = options_.byte_order == ByteOrder::little;
    const Word w = to_link(word.word);
    for (std::size_t i = 0; i < kFrameBytes; ++i)
        out[i] = static_cast<std::byte>(w >> (8 * (little ? i : kFrameBytes - 1 - i)));
    return kFrameBytes;
}

}  // namespace hilgate::a429
