#include "drivers/arinc429/framer_cobs.hpp"

#include "drivers/arinc429/cobs.hpp"

namespace hilgate::a429 {

namespace {
std::uint32_t load32(const std::uint8_t* p, ByteOrder order) {
    if (order == ByteOrder::little)
        return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
               std::uint32_t{p[3]} << 24;
    return std::uint32_t{p[3]} | std::uint32_t{p[2]} << 8 | std::uint32_t{p[1]} << 16 |
           std::uint32_t{p[0]} << 24;
}
void store32(std::uint8_t* p, std::uint32_t v, ByteOrder order) {
    for (int i = 0; i < 4; ++i) {
        const int shift = order == ByteOrder::little ? 8 * i : 8 * (3 - i);
        p[i] = static_cast<std::uint8_t>(v >> shift);
    }
}
}  // namespace

void CobsTimestampFramer::feed(std::span<const std::byte> bytes, WordSink& sink) {
    for (const std::byte raw : bytes) {
        const auto b = static_cast<std::uint8_t>(raw);
        if (b == 0) {
            end_of_frame(sink);
            continue;
        }
        if (length_ < kStuffedBytes) {
            frame_[length_++] = b;
            continue;
        }
        if (!overflow_) {
            overflow_ = true;
            if (synced_) ++counters_.overruns;
        }
        ++counters_.garbage_bytes;
    }
}

void CobsTimestampFramer::restart() {
    if (length_ > 0 && synced_ && !overflow_) ++counters_.framing_errors;  // a frame cut short by the unplug
    counters_.garbage_bytes += length_;
    length_ = 0;
    overflow_ = false;
    synced_ = false;  // until the next delimiter, bytes belong to a frame we joined half-way
}

void CobsTimestampFramer::end_of_frame(WordSink& sink) {
    const std::size_t length = length_;
    const bool overflow = overflow_;
    const bool synced = synced_;
    length_ = 0;
    overflow_ = false;
    synced_ = true;
    if (length == 0) return;  // back-to-back delimiters are idle fill
    std::array<std::uint8_t, kRecordBytes> record{};
    const bool decoded =
        !overflow && length == kStuffedBytes && cobs::decode({frame_.data(), length}, record) == kRecordBytes;
    if (!decoded) {
        // Before the first delimiter a short frame is one we joined half-way: garbage, not a framing error.
        if (synced && !overflow) ++counters_.framing_errors;
        counters_.garbage_bytes += length;
        return;
    }
    const std::uint32_t stamp = load32(record.data(), ByteOrder::little);
    deliver(sink, load32(record.data() + 4, options_.byte_order), static_cast<std::uint8_t>(stamp >> 31),
            stamp & 0x7FFFFFFFu);
}

std::size_t CobsTimestampFramer::encode(const ReceivedWord& word, std::span<std::byte> out) const {
    if (out.size() < kFrameBytes || word.channel > 1) return 0;
    std::array<std::uint8_t, kRecordBytes> record{};
    const std::uint32_t stamp = (word.timestamp_us.value_or(0) & 0x7FFFFFFFu) | std::uint32_t{word.channel}
                                                                                    << 31;
    store32(record.data(), stamp, ByteOrder::little);
    store32(record.data() + 4, to_link(word.word), options_.byte_order);
    auto* dst = reinterpret_cast<std::uint8_t*>(out.data());
    const std::size_t n = cobs::encode(record, {dst, kStuffedBytes});
    dst[n] = 0;
    return n + 1;
}

}  // namespace hilgate::a429
