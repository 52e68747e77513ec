#include "drivers/arinc429/word.hpp"

#include <charconv>
#include <cstdio>

namespace hilgate::a429 {

std::optional<std::uint8_t> parse_label(std::string_view text) {
    if (text.empty() || text.size() > 3) return std::nullopt;
    unsigned value = 0;
    for (char c : text) {
        if (c < '0' || c > '7') return std::nullopt;
        value = value * 8 + static_cast<unsigned>(c - '0');
    }
    if (value > 0377) return std::nullopt;
    return static_cast<std::uint8_t>(value);
}

std::string format_label(std::uint8_t label) {
    char out[4];
    std::snprintf(out, sizeof out, "%03o", static_cast<unsigned>(label));
    return out;
}

std::optional<Word> parse_word(std::string_view text) {
    if (text.starts_with("0x") || text.starts_with("0X")) text.remove_prefix(2);
    if (text.empty() || text.size() > 8) return std::nullopt;
    Word value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value, 16);
    if (ec != std::errc{} || end != text.data() + text.size()) return std::nullopt;
    return value;
}

std::string format_word(Word w) {
    char out[11];
    std::snprintf(out, sizeof out, "0x%08X", w);
    return out;
}

}  // namespace hilgate::a429
