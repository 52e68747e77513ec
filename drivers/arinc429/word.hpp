#pragma once
// ARINC-429 word layout. Inside hilgate a word is always held in *wire* order: integer bit 0 is ARINC bit 1,
// so the label's MSB sits in bit 0 (the ARINC 429 Part 1 table convention). Words in *readable* order (the low
// byte already reads as the label, as many interface cards present it) are converted once at the edge.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace hilgate::a429 {

using Word = std::uint32_t;

enum class LabelOrder : std::uint8_t { wire, readable };

constexpr std::uint8_t reverse_bits(std::uint8_t b) {
    b = static_cast<std::uint8_t>((b & 0xF0u) >> 4 | (b & 0x0Fu) << 4);
    b = static_cast<std::uint8_t>((b & 0xCCu) >> 2 | (b & 0x33u) << 2);
    return static_cast<std::uint8_t>((b & 0xAAu) >> 1 | (b & 0x55u) << 1);
}

// Converting between orders only reverses the label byte, so the same function goes both ways.
constexpr Word convert_order(Word w, LabelOrder from, LabelOrder to) {
    if (from == to) return w;
    return (w & 0xFFFFFF00u) | reverse_bits(static_cast<std::uint8_t>(w & 0xFFu));
}

// ARINC bit n (1..32) of a wire-order word.
constexpr bool bit(Word w, int arinc_bit) { return (w >> (arinc_bit - 1)) & 1u; }

// The label as people write it (octal 203 is the value 0203 = 131).
constexpr std::uint8_t label_of(Word w) { return reverse_bits(static_cast<std::uint8_t>(w & 0xFFu)); }
constexpr unsigned sdi_of(Word w) { return (w >> 8) & 0x3u; }
constexpr unsigned ssm_of(Word w) { return (w >> 29) & 0x3u; }
constexpr bool parity_ok(Word w) { return (__builtin_popcount(w) & 1) == 1; }  // odd parity over 32 bits
constexpr Word with_parity(Word w) {
    w &= 0x7FFFFFFFu;
    return (__builtin_popcount(w) & 1) ? w : (w | 0x80000000u);
}

constexpr Word make_word(std::uint8_t label, unsigned sdi, std::uint32_t data_bits_11_29, unsigned ssm) {
    const Word w = reverse_bits(label) | (sdi & 0x3u) << 8 | (data_bits_11_29 & 0x7FFFFu) << 10 | (ssm & 0x3u) << 29;
    return with_parity(w);
}

// "203" -> 0203. Empty when not 1-3 octal digits or above 377.
std::optional<std::uint8_t> parse_label(std::string_view text);
std::string format_label(std::uint8_t label);  // always three digits: 0076 -> "076"

// "0x657E40C1" or "657E40C1" -> word; empty when not hex or wider than 32 bits.
std::optional<Word> parse_word(std::string_view text);
std::string format_word(Word w);  // "0x657E40C1"

}  // namespace hilgate::a429
