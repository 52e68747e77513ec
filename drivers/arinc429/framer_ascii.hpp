#pragma once
// Terminal-style converters: one word per text line.
//   line      = [channel] word [timestamp] EOL
//   channel   = one upper-case letter, 'A' = channel 0 ... 'Z' = 25, either glued to the word ("A657E40C1")
//               or followed by blanks ("A 657E40C1"); no letter means channel 0
//   word      = exactly 8 hex digits (either case), the 32-bit word as an integer, most significant digit
//   first timestamp = blanks, then 1-10 decimal digits of µs (at most 2^32-1) EOL       = CR, LF or CRLF;
//   blank lines are ignored
// The encoder writes "A 657E40C1 123456\r\n" (no timestamp field when the word has none).
#include <array>

#include "drivers/arinc429/framer.hpp"

namespace hilgate::a429 {

class AsciiLineFramer final : public Framer {
  public:
    static constexpr std::size_t kMaxLineBytes = 40;  // longest encoded line is 21 characters before CR LF

    explicit AsciiLineFramer(FramerOptions options = {}) : Framer(options) {}
    std::string_view name() const override { return "ascii"; }
    void feed(std::span<const std::byte> bytes, WordSink& sink) override;
    void restart() override;
    std::size_t encode(const ReceivedWord& word, std::span<std::byte> out) const override;
    std::size_t max_frame_bytes() const override { return 23; }  // "A E57E40C1 4294967295\r\n"

  private:
    void end_of_line(WordSink& sink);
    void append(const char* from, const char* to);
    void line(std::string_view text, WordSink& sink);

    std::array<char, kMaxLineBytes> line_{};
    std::size_t length_ = 0;
    bool overflow_ = false;
};

}  // namespace hilgate::a429
