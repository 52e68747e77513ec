#include "drivers/arinc429/framer_ascii.hpp"

#include <charconv>
#include <cstdio>
#include <string_view>

namespace hilgate::a429 {

namespace {
bool is_blank(char c) {
    return c == ' ' || c == '\t';
}
bool is_hex(char c) {
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
}
bool is_channel_letter(char c) {
    return c >= 'A' && c <= 'Z';
}

std::string_view next_token(std::string_view& rest) {
    while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
    std::size_t n = 0;
    while (n < rest.size() && !is_blank(rest[n])) ++n;
    const std::string_view token = rest.substr(0, n);
    rest.remove_prefix(n);
    return token;
}

bool all_hex(std::string_view s) {
    for (char c : s)
        if (!is_hex(c)) return false;
    return true;
}

struct Line {
    Word word = 0;
    std::uint8_t channel = 0;
    std::optional<std::uint32_t> timestamp_us;
};

std::optional<Line> parse_line(std::string_view text) {
    Line line;
    std::string_view token = next_token(text);
    if (token.size() == 1 && is_channel_letter(token[0])) {
        line.channel = static_cast<std::uint8_t>(token[0] - 'A');
        token = next_token(text);
    } else if (token.size() == 9 && is_channel_letter(token[0])) {
        line.channel = static_cast<std::uint8_t>(token[0] - 'A');
        token.remove_prefix(1);
    }
    if (token.size() != 8 || !all_hex(token)) return std::nullopt;
    std::from_chars(token.data(), token.data() + token.size(), line.word, 16);
    const std::string_view stamp = next_token(text);
    if (!stamp.empty()) {
        std::uint32_t us = 0;
        const auto [end, ec] = std::from_chars(stamp.data(), stamp.data() + stamp.size(), us, 10);
        if (ec != std::errc{} || end != stamp.data() + stamp.size() || stamp.size() > 10) return std::nullopt;
        line.timestamp_us = us;
    }
    if (!next_token(text).empty()) return std::nullopt;
    return line;
}
}  // namespace

void AsciiLineFramer::feed(std::span<const std::byte> bytes, WordSink& sink) {
    for (const std::byte raw : bytes) {
        const char c = static_cast<char>(raw);
        if (c == '\r' || c == '\n') {
            end_of_line(sink);
            continue;
        }
        if (length_ < kMaxLineBytes) {
            line_[length_++] = c;
            continue;
        }
        if (!overflow_) {
            overflow_ = true;
            ++counters_.overruns;
            counters_.garbage_bytes += length_;
        }
        ++counters_.garbage_bytes;
    }
}

void AsciiLineFramer::end_of_line(WordSink& sink) {
    const std::size_t length = length_;
    const bool overflow = overflow_;
    length_ = 0;
    overflow_ = false;
    if (overflow) return;
    const std::string_view text(line_.data(), length);
    if (text.find_first_not_of(" \t") == std::string_view::npos) return;
    if (const auto line = parse_line(text)) {
        deliver(sink, line->word, line->channel, line->timestamp_us);
        return;
    }
    ++counters_.framing_errors;
    counters_.garbage_bytes += length;
}

std::size_t AsciiLineFramer::encode(const ReceivedWord& word, std::span<std::byte> out) const {
    if (word.channel > 25) return 0;
    char text[32];
    const int n =
        word.timestamp_us
            ? std::snprintf(text, sizeof text, "%c %08X %u\r\n", 'A' + word.channel, to_link(word.word),
                            static_cast<unsigned>(*word.timestamp_us))
            : std::snprintf(text, sizeof text, "%c %08X\r\n", 'A' + word.channel, to_link(word.word));
    if (n <= 0 || static_cast<std::size_t>(n) > out.size()) return 0;
    for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = static_cast<std::byte>(text[i]);
    return static_cast<std::size_t>(n);
}

}  // namespace hilgate::a429
