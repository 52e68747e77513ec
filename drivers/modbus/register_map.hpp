#pragma once
// Modbus register maps: where a named parameter lives (table, address), how its registers encode it (type,
// word order) and how raw numbers become engineering values (value = raw * scale + offset, in `unit`).
// The word-order conversions are our own: libmodbus 3.1.6's float helpers put BADC on the wire for "abcd".
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <tl/expected.hpp>

namespace hilgate::modbus {

enum class Table : std::uint8_t { coil, discrete, input, holding };
enum class ValueType : std::uint8_t { boolean, u16, i16, u32, i32, f32, u64, i64, f64, bits, string };

// Byte letters name the big-endian bytes of the value (A most significant). ABCD is the Modbus default;
// CDAB swaps words, BADC swaps bytes inside each register, DCBA does both. For 64-bit values the same two
// swaps apply to all four registers (CDAB = least significant register first).
enum class WordOrder : std::uint8_t { abcd, cdab, badc, dcba };

// Per-value health as the bridge sees it; the client sets it per poll, the server publishes it in status
// words.
enum class Status : std::uint8_t { ok, stale, timeout, exception, crc_error, decode_error, not_polled };

enum class CodecError : std::uint8_t {
    short_input,   // fewer registers than the type needs
    out_of_range,  // the value does not fit the type after scale/offset (never wrapped silently)
    not_a_number,  // NaN or infinity for an integer type
    not_numeric,   // strings are not doubles: use encode_string/decode_string
};

struct MapEntry {
    std::string name;
    Table table = Table::holding;
    std::uint16_t address = 0;  // 0-based protocol address
    ValueType type = ValueType::u16;
    WordOrder order = WordOrder::abcd;
    double scale = 1.0;
    double offset = 0.0;
    std::string unit;
    std::uint8_t bit_offset = 0;  // bits: first bit inside the register (0 = LSB)
    std::uint8_t bit_width = 1;   // bits: 1..16
    std::uint16_t string_registers =
        0;                        // string: registers reserved (2 chars each, first char in the high byte)
    std::uint32_t period_ms = 0;  // client poll period; 0 = the device's default
};

// Registers (or bits, for coil/discrete tables) the entry occupies.
std::uint16_t register_count(const MapEntry& entry);
bool is_bit_table(Table table);

// Raw integer/float <-> registers in a word order; `words` is 1, 2 or 4 registers. Exposed for tests and
// tools.
void put_words(std::uint64_t raw, std::span<std::uint16_t> dest, WordOrder order);
std::uint64_t get_words(std::span<const std::uint16_t> src, WordOrder order);

// Writes register_count(entry) registers into dest (for bit fields only the field's bits change).
tl::expected<void, CodecError> encode(const MapEntry& entry, double value, std::span<std::uint16_t> dest);
tl::expected<double, CodecError> decode(const MapEntry& entry, std::span<const std::uint16_t> src);

// Strings: ASCII, two characters per register, padded with NUL; decode stops at the first NUL.
tl::expected<void, CodecError> encode_string(const MapEntry& entry, std::string_view text,
                                             std::span<std::uint16_t> dest);
tl::expected<std::string, CodecError> decode_string(const MapEntry& entry,
                                                    std::span<const std::uint16_t> src);

std::string_view to_string(Table table);
std::string_view to_string(ValueType type);
std::string_view to_string(WordOrder order);
std::string_view to_string(Status status);
std::string_view to_string(CodecError error);
std::optional<Table> parse_table(std::string_view text);
std::optional<ValueType> parse_value_type(std::string_view text);
std::optional<WordOrder> parse_word_order(std::string_view text);  // "ABCD" or "abcd"

}  // namespace hilgate::modbus
