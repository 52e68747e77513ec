#pragma once
// Bare 32-bit words, 4 bytes each, in either byte order, with nothing around them (the Transas tester's "log"
// format, many simple converters). The only frame sync is inter-byte silence: the port reader calls gap()
// when the line has been quiet for longer than a few byte times, and a partial word is dropped there.
#include <array>

#include "drivers/arinc429/framer.hpp"

namespace hilgate::a429 {

class RawWordFramer final : public Framer {
  public:
    static constexpr std::size_t kFrameBytes = 4;

    explicit RawWordFramer(FramerOptions options = {}) : Framer(options) {}
    std::string_view name() const override {
        return options_.byte_order == ByteOrder::little ? "raw-le" : "raw-be";
    }
    void feed(std::span<const std::byte> bytes, WordSink& sink) override;
    void gap() override;
    std::size_t encode(const ReceivedWord& word, std::span<std::byte> out) const override;
    std::size_t max_frame_bytes() const override { return kFrameBytes; }

  private:
    std::array<std::uint8_t, kFrameBytes> bytes_{};
    std::size_t have_ = 0;
};

}  // namespace hilgate::a429
