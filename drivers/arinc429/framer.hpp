#pragma once
// Serial ARINC-429 converter framings: how a converter box packs received words into a byte stream, and back.
// Each framer is pure: it is fed byte spans (any split, down to one byte at a time), emits words to a sink
// and counts everything it throws away. No allocation on the frame path. See docs in each class for the
// layout.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <tl/expected.hpp>

#include "drivers/arinc429/word.hpp"

namespace hilgate::a429 {

struct ReceivedWord {
    Word word = 0;             // always wire order inside hilgate, whatever the converter sends
    std::uint8_t channel = 0;  // receive channel of the converter (0 = RX1)
    std::optional<std::uint32_t> timestamp_us;  // converter's clock, when the framing carries one
};

struct FramerCounters {
    std::uint64_t words = 0;           // words delivered to the sink (including those with bad parity)
    std::uint64_t framing_errors = 0;  // frames thrown away: bad stuffing, bad length, bad digits, cut short
    std::uint64_t parity_errors = 0;   // delivered words whose odd parity fails
    std::uint64_t garbage_bytes = 0;   // bytes discarded while looking for the next frame start
    std::uint64_t overruns = 0;        // frames longer than the framing allows (lost delimiter, runaway line)
};

class WordSink {
  public:
    virtual void on_word(const ReceivedWord& word) = 0;

  protected:
    ~WordSink() = default;
};

enum class ByteOrder : std::uint8_t { little, big };

struct FramerOptions {
    LabelOrder label_order = LabelOrder::wire;  // how the converter presents the word's label byte
    ByteOrder byte_order = ByteOrder::little;   // byte order of the 32-bit word on the link (cobs, raw)
};

// One converter framing, chosen per port at run time. Decoders resynchronise on the next frame start after
// garbage; the frame in which the garbage fell is lost and counted.
class Framer {
  public:
    virtual ~Framer() = default;
    virtual std::string_view name() const = 0;

    virtual void feed(std::span<const std::byte> bytes, WordSink& sink) = 0;
    // The caller saw the line go quiet (inter-byte silence): a partial frame is dropped and counted.
    virtual void gap() {}
    // The stream started again (the device was unplugged and reopened): a partial frame from before is dropped
    // and counted, so no word is made of bytes from both sides; the first bytes after may join a frame half-way.
    virtual void restart() { gap(); }

    // Writes one frame for `word` into `out`; returns the bytes written, 0 if `out` is too small or the word
    // cannot be represented (e.g. a channel the framing has no bits for).
    virtual std::size_t encode(const ReceivedWord& word, std::span<std::byte> out) const = 0;
    virtual std::size_t max_frame_bytes() const = 0;

    const FramerCounters& counters() const { return counters_; }

  protected:
    explicit Framer(FramerOptions options) : options_(options) {}
    // Converts a word from the converter's label order to wire order, counts it and its parity, delivers it.
    void deliver(WordSink& sink, Word link_word, std::uint8_t channel, std::optional<std::uint32_t> ts) {
        ReceivedWord rx{convert_order(link_word, options_.label_order, LabelOrder::wire), channel, ts};
        ++counters_.words;
        if (!parity_ok(rx.word)) ++counters_.parity_errors;
        sink.on_word(rx);
    }
    Word to_link(Word wire_word) const {
        return convert_order(wire_word, LabelOrder::wire, options_.label_order);
    }

    FramerOptions options_;
    FramerCounters counters_;
};

// The framings by name: "cobs", "sync7", "ascii", "raw-le", "raw-be" ("raw-le"/"raw-be" set the byte order,
// overriding options.byte_order). Unknown name: the error lists the known ones.
tl::expected<std::unique_ptr<Framer>, std::string> make_framer(std::string_view name,
                                                               FramerOptions options = {});
std::span<const std::string_view> framer_names();

std::optional<LabelOrder> parse_label_order(std::string_view text);  // "wire" | "readable"

}  // namespace hilgate::a429
