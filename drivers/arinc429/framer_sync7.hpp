#pragma once
// Transas-tester "raw" framing (schn27/arinc429tester): 5 bytes carry 35 bits, 7 per byte; the top bit of a
// byte is 1 on the first byte of a frame only, which is the sync. The bits go in bus order, ARINC bit 1
// first, most significant payload bit of each byte first (the layout documented by schn27, not the bit
// permutation of the tester's buggy firmware):
//   byte 0  [1 a1  a2  a3  a4  a5  a6  a7 ]
//   byte 1  [0 a8  a9  a10 a11 a12 a13 a14]
//   byte 2  [0 a15 a16 a17 a18 a19 a20 a21]
//   byte 3  [0 a22 a23 a24 a25 a26 a27 a28]
//   byte 4  [0 a29 a30 a31 a32 0   0   0  ]   (the 3 spare bits are sent as 0 and ignored on receive)
// So the word arrives in wire order by construction; there is no channel and no timestamp.
#include <cstdint>

#include "drivers/arinc429/framer.hpp"

namespace hilgate::a429 {

class Sync7Framer final : public Framer {
  public:
    static constexpr std::size_t kFrameBytes = 5;

    explicit Sync7Framer(FramerOptions options = {}) : Framer(options) {}
    std::string_view name() const override { return "sync7"; }
    void feed(std::span<const std::byte> bytes, WordSink& sink) override;
    void gap() override;
    std::size_t encode(const ReceivedWord& word, std::span<std::byte> out) const override;
    std::size_t max_frame_bytes() const override { return kFrameBytes; }

  private:
    std::uint64_t bits_ = 0;
    std::size_t have_ = 0;  // bytes of the current frame; 0 = waiting for a sync byte
};

}  // namespace hilgate::a429
