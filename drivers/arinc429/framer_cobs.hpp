#pragma once
// NAV429-shield recorder framing (Art-ut-Kia ARINC-429-recorder): an 8-byte record, COBS-stuffed to 9 bytes,
// then a 0x00 delimiter; 10 bytes per word.
//   record[0..3]  little-endian u32: bits 0-30 = receive time in µs (wraps every 2^31 µs), bit 31 = channel
//   record[4..7]  the 32-bit word, little-endian (FramerOptions::byte_order can say big)
#include <array>

#include "drivers/arinc429/framer.hpp"

namespace hilgate::a429 {

class CobsTimestampFramer final : public Framer {
  public:
    static constexpr std::size_t kRecordBytes = 8;
    static constexpr std::size_t kStuffedBytes = 9;
    static constexpr std::size_t kFrameBytes = 10;  // with the delimiter

    explicit CobsTimestampFramer(FramerOptions options = {}) : Framer(options) {}
    std::string_view name() const override { return "cobs"; }
    void feed(std::span<const std::byte> bytes, WordSink& sink) override;
    void restart() override;
    std::size_t encode(const ReceivedWord& word, std::span<std::byte> out) const override;
    std::size_t max_frame_bytes() const override { return kFrameBytes; }

  private:
    void end_of_frame(WordSink& sink);

    std::array<std::uint8_t, kStuffedBytes> frame_{};
    std::size_t length_ = 0;
    bool synced_ =
        false;  // a delimiter has been seen; a bad frame before it was cut by our start, not an error
    bool overflow_ = false;  // current frame ran past kStuffedBytes; skip to the next delimiter
};

}  // namespace hilgate::a429
