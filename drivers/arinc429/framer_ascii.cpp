#include "drivers/arinc429/framer_ascii.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <cstdio>
#include <string_view>

namespace hilgate::a429 {

namespace {
bool is_blank(char c) {
    return c == ' ' || c == '\t';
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

// The next CR or LF: two vectorised memchr over a line's worth of bytes beat a byte loop.
const char* find_eol(const char* p, const char* end) {
    while (p < end) {
        const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(end - p), 64);
        const auto* cr = static_cast<const char*>(std::memchr(p, '\r', n));
        const auto* lf = static_cast<const char*>(std::memchr(p, '\n', cr ? static_cast<std::size_t>(cr - p) : n));
        if (lf) return lf;
        if (cr) return cr;
        p += n;
    }
    return end;
}

int hex_value(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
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
    if (token.size() != 8) return std::nullopt;
    for (char c : token) {
        const int digit = hex_value(c);
        if (digit < 0) return std::nullopt;
        line.word = line.word << 4 | static_cast<Word>(digit);
    }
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
    const char* p = reinterpret_cast<const char*>(bytes.data());
    const char* const end = p + bytes.size();
    while (p < end) {
        const char* eol = find_eol(p, end);
        if (length_ == 0 && !overflow_ && eol < end) {
            // The common case: a whole line inside this read, parsed where it lies (no copy).
            if (static_cast<std::size_t>(eol - p) <= kMaxLineBytes) {
                line(std::string_view(p, static_cast<std::size_t>(eol - p)), sink);
            } else {
                ++counters_.overruns;
                counters_.garbage_bytes += static_cast<std::size_t>(eol - p);
            }
            p = eol + 1;
            continue;
        }
        append(p, eol);
        if (eol == end) break;
        end_of_line(sink);
        p = eol + 1;
    }
}

void AsciiLineFramer::append(const char* from, const char* to) {
    for (; from < to; ++from) {
        if (length_ < kMaxLineBytes) {
            line_[length_++] = *from;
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

void AsciiLineFramer::restart() {
    if (length_ > 0 && !overflow_) {  // a line cut short by the unplug
        ++counters_.framing_errors;
        counters_.garbage_bytes += length_;
    }
    length_ = 0;
    overflow_ = true;  // skipped to the next end of line: the first bytes after may be the tail of a line
}

void AsciiLineFramer::end_of_line(WordSink& sink) {
    const std::size_t length = length_;
    const bool overflow = overflow_;
    length_ = 0;
    overflow_ = false;
    if (overflow) return;
    line(std::string_view(line_.data(), length), sink);
}

void AsciiLineFramer::line(std::string_view text, WordSink& sink) {
    if (text.empty() || text.find_first_not_of(" \t") == std::string_view::npos) return;
    if (const auto parsed = parse_line(text)) {
        deliver(sink, parsed->word, parsed->channel, parsed->timestamp_us);
        return;
    }
    ++counters_.framing_errors;
    counters_.garbage_bytes += text.size();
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
