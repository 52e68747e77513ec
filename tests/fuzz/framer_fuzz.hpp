#pragma once
// The fuzz body shared by every converter framing's target (framer_<name>_fuzz.cpp).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "drivers/arinc429/framer.hpp"

namespace framer_fuzz {
struct Collect final : hilgate::a429::WordSink {
    std::vector<hilgate::a429::ReceivedWord> words;
    void on_word(const hilgate::a429::ReceivedWord& w) override { words.push_back(w); }
};
}  // namespace framer_fuzz

// Any bytes in any split must not crash, the counters must add up, and every delivered word must survive
// encode -> decode unchanged. The first byte picks the chunk size, label order and byte order.
inline int fuzz_framer(std::string_view name, const std::uint8_t* data, std::size_t size) {
    using namespace hilgate::a429;
    if (size < 2) return 0;
    // First byte: chunk size and label order; the rest is the stream, fed with a gap() between chunks on odd
    // sizes.
    const std::size_t chunk = 1 + (data[0] & 0x3F);
    const FramerOptions options{(data[0] & 0x40) ? LabelOrder::readable : LabelOrder::wire,
                                (data[0] & 0x80) ? ByteOrder::big : ByteOrder::little};
    auto framer = std::move(*make_framer(name, options));
    framer_fuzz::Collect sink;
    const auto stream = std::as_bytes(std::span(data + 1, size - 1));
    for (std::size_t at = 0; at < stream.size(); at += chunk) {
        framer->feed(stream.subspan(at, std::min(chunk, stream.size() - at)), sink);
        if (chunk % 2) framer->gap();
    }
    const auto& c = framer->counters();
    if (c.words != sink.words.size() || c.garbage_bytes > stream.size() || c.parity_errors > c.words)
        __builtin_trap();
    for (const auto& w : sink.words) {
        std::byte frame[64];
        const std::size_t n = framer->encode(w, frame);
        if (n == 0 || n > framer->max_frame_bytes()) __builtin_trap();
        auto again = std::move(*make_framer(name, options));
        framer_fuzz::Collect back;
        again->feed(std::span(frame, n), back);
        if (back.words.size() != 1 || back.words[0].word != w.word || back.words[0].channel != w.channel ||
            back.words[0].timestamp_us != w.timestamp_us)
            __builtin_trap();
    }
    return 0;
}
