#include "drivers/modbus/register_map.hpp"

#include <array>
#include <bit>
#include <cctype>
#include <cmath>

namespace hilgate::modbus {

namespace {

constexpr std::uint16_t swap_bytes(std::uint16_t w) {
    return static_cast<std::uint16_t>(w << 8 | w >> 8);
}
constexpr bool swaps_words(WordOrder o) {
    return o == WordOrder::cdab || o == WordOrder::dcba;
}
constexpr bool swaps_bytes(WordOrder o) {
    return o == WordOrder::badc || o == WordOrder::dcba;
}

std::uint16_t words_of(ValueType type) {
    switch (type) {
        case ValueType::u32:
        case ValueType::i32:
        case ValueType::f32:
            return 2;
        case ValueType::u64:
        case ValueType::i64:
        case ValueType::f64:
            return 4;
        default:
            return 1;
    }
}

// Integer limits as doubles; the upper bound is exclusive so 2^64 itself is rejected.
struct Range {
    double min, max_exclusive;
};
Range range_of(ValueType type) {
    switch (type) {
        case ValueType::u16:
            return {0.0, 65536.0};
        case ValueType::i16:
            return {-32768.0, 32768.0};
        case ValueType::u32:
            return {0.0, 4294967296.0};
        case ValueType::i32:
            return {-2147483648.0, 2147483648.0};
        case ValueType::u64:
            return {0.0, 18446744073709551616.0};
        case ValueType::i64:
            return {-9223372036854775808.0, 9223372036854775808.0};
        default:
            return {0.0, 0.0};
    }
}

tl::expected<std::uint64_t, CodecError> integer_raw(ValueType type, double raw) {
    if (!std::isfinite(raw)) return tl::unexpected(CodecError::not_a_number);
    const double rounded = std::nearbyint(raw);
    const Range r = range_of(type);
    if (rounded < r.min || rounded >= r.max_exclusive) return tl::unexpected(CodecError::out_of_range);
    if (r.min < 0) return static_cast<std::uint64_t>(static_cast<std::int64_t>(rounded));
    return static_cast<std::uint64_t>(rounded);
}

double raw_value(ValueType type, std::uint64_t raw) {
    switch (type) {
        case ValueType::i16:
            return static_cast<std::int16_t>(raw);
        case ValueType::i32:
            return static_cast<std::int32_t>(raw);
        case ValueType::i64:
            return static_cast<double>(static_cast<std::int64_t>(raw));
        case ValueType::f32:
            return std::bit_cast<float>(static_cast<std::uint32_t>(raw));
        case ValueType::f64:
            return std::bit_cast<double>(raw);
        default:
            return static_cast<double>(raw);
    }
}

tl::expected<void, CodecError> encode_bits(const MapEntry& e, double raw, std::span<std::uint16_t> dest) {
    if (!std::isfinite(raw)) return tl::unexpected(CodecError::not_a_number);
    const unsigned width = e.bit_width == 0 ? 1 : e.bit_width;
    const double rounded = std::nearbyint(raw);
    if (rounded < 0 || rounded >= std::ldexp(1.0, static_cast<int>(width)) || e.bit_offset + width > 16)
        return tl::unexpected(CodecError::out_of_range);
    const std::uint32_t mask = ((1u << width) - 1u) << e.bit_offset;
    const std::uint32_t bits = static_cast<std::uint32_t>(rounded) << e.bit_offset;
    dest[0] = static_cast<std::uint16_t>((dest[0] & ~mask) | (bits & mask));
    return {};
}

}  // namespace

bool is_bit_table(Table table) {
    return table == Table::coil || table == Table::discrete;
}

std::uint16_t register_count(const MapEntry& entry) {
    if (entry.type == ValueType::string) return entry.string_registers;
    return words_of(entry.type);
}

void put_words(std::uint64_t raw, std::span<std::uint16_t> dest, WordOrder order) {
    const std::size_t n = dest.size();
    for (std::size_t i = 0; i < n; ++i) {
        auto w = static_cast<std::uint16_t>(raw >> (16 * (n - 1 - i)));
        if (swaps_bytes(order)) w = swap_bytes(w);
        dest[swaps_words(order) ? n - 1 - i : i] = w;
    }
}

std::uint64_t get_words(std::span<const std::uint16_t> src, WordOrder order) {
    const std::size_t n = src.size();
    std::uint64_t raw = 0;
    for (std::size_t i = 0; i < n; ++i) {
        std::uint16_t w = src[swaps_words(order) ? n - 1 - i : i];
        if (swaps_bytes(order)) w = swap_bytes(w);
        raw = raw << 16 | w;
    }
    return raw;
}

tl::expected<void, CodecError> encode(const MapEntry& e, double value, std::span<std::uint16_t> dest) {
    if (e.type == ValueType::string) return tl::unexpected(CodecError::not_numeric);
    const std::uint16_t n = register_count(e);
    if (dest.size() < n) return tl::unexpected(CodecError::short_input);
    const double shifted = e.offset == 0.0 ? value : value - e.offset;
    const double raw = shifted / (e.scale == 0.0 ? 1.0 : e.scale);
    switch (e.type) {
        case ValueType::boolean:
            dest[0] = raw != 0.0 ? 1 : 0;
            return {};
        case ValueType::bits:
            return encode_bits(e, raw, dest);
        case ValueType::f32: {
            if (std::isfinite(raw) && std::fabs(raw) > 3.4028234663852886e38)
                return tl::unexpected(CodecError::out_of_range);
            put_words(std::bit_cast<std::uint32_t>(static_cast<float>(raw)), dest.first(n), e.order);
            return {};
        }
        case ValueType::f64:
            put_words(std::bit_cast<std::uint64_t>(raw), dest.first(n), e.order);
            return {};
        default: {
            auto bits = integer_raw(e.type, raw);
            if (!bits) return tl::unexpected(bits.error());
            put_words(*bits, dest.first(n), e.order);
            return {};
        }
    }
}

tl::expected<double, CodecError> decode(const MapEntry& e, std::span<const std::uint16_t> src) {
    if (e.type == ValueType::string) return tl::unexpected(CodecError::not_numeric);
    const std::uint16_t n = register_count(e);
    if (src.size() < n) return tl::unexpected(CodecError::short_input);
    double raw = 0;
    if (e.type == ValueType::boolean) {
        raw = src[0] != 0 ? 1.0 : 0.0;
    } else if (e.type == ValueType::bits) {
        const unsigned width = e.bit_width == 0 ? 1 : e.bit_width;
        if (e.bit_offset + width > 16) return tl::unexpected(CodecError::out_of_range);
        raw = static_cast<double>((src[0] >> e.bit_offset) & ((1u << width) - 1u));
    } else {
        raw = raw_value(e.type, get_words(src.first(n), e.order));
    }
    // Adding a zero offset would turn -0.0 into +0.0, which then no longer encodes back to the same
    // registers.
    const double scaled = raw * e.scale;
    return e.offset == 0.0 ? scaled : scaled + e.offset;
}

tl::expected<void, CodecError> encode_string(const MapEntry& e, std::string_view text,
                                             std::span<std::uint16_t> dest) {
    const std::size_t n = e.string_registers;
    if (dest.size() < n) return tl::unexpected(CodecError::short_input);
    if (text.size() > 2 * n) return tl::unexpected(CodecError::out_of_range);
    for (std::size_t i = 0; i < n; ++i) {
        const auto hi = static_cast<std::uint8_t>(2 * i < text.size() ? text[2 * i] : 0);
        const auto lo = static_cast<std::uint8_t>(2 * i + 1 < text.size() ? text[2 * i + 1] : 0);
        dest[i] = static_cast<std::uint16_t>(hi << 8 | lo);
    }
    return {};
}

tl::expected<std::string, CodecError> decode_string(const MapEntry& e, std::span<const std::uint16_t> src) {
    const std::size_t n = e.string_registers;
    if (src.size() < n) return tl::unexpected(CodecError::short_input);
    std::string out;
    for (std::size_t i = 0; i < n; ++i) {
        for (const char c : {static_cast<char>(src[i] >> 8), static_cast<char>(src[i] & 0xFF)}) {
            if (c == '\0') return out;
            out.push_back(c);
        }
    }
    return out;
}

std::string_view to_string(Table t) {
    constexpr std::array<std::string_view, 4> names{"coil", "discrete", "input", "holding"};
    return names[static_cast<std::size_t>(t)];
}
std::string_view to_string(ValueType t) {
    constexpr std::array<std::string_view, 11> names{"bool", "u16", "i16", "u32",  "i32",   "f32",
                                                     "u64",  "i64", "f64", "bits", "string"};
    return names[static_cast<std::size_t>(t)];
}
std::string_view to_string(WordOrder o) {
    constexpr std::array<std::string_view, 4> names{"ABCD", "CDAB", "BADC", "DCBA"};
    return names[static_cast<std::size_t>(o)];
}
std::string_view to_string(Status s) {
    constexpr std::array<std::string_view, 7> names{"ok",        "stale",        "timeout",   "exception",
                                                    "crc_error", "decode_error", "not_polled"};
    return names[static_cast<std::size_t>(s)];
}
std::string_view to_string(CodecError e) {
    constexpr std::array<std::string_view, 4> names{"short input", "out of range", "not a number",
                                                    "not numeric"};
    return names[static_cast<std::size_t>(e)];
}

std::optional<Table> parse_table(std::string_view text) {
    for (auto t : {Table::coil, Table::discrete, Table::input, Table::holding})
        if (to_string(t) == text) return t;
    return std::nullopt;
}
std::optional<ValueType> parse_value_type(std::string_view text) {
    for (int i = 0; i <= static_cast<int>(ValueType::string); ++i)
        if (to_string(static_cast<ValueType>(i)) == text) return static_cast<ValueType>(i);
    return std::nullopt;
}
std::optional<WordOrder> parse_word_order(std::string_view text) {
    std::string upper(text);
    for (auto& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    for (auto o : {WordOrder::abcd, WordOrder::cdab, WordOrder::badc, WordOrder::dcba})
        if (to_string(o) == upper) return o;
    return std::nullopt;
}

}  // namespace hilgate::modbus
