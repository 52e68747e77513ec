#pragma once
// Signal maps for CAN devices that are not CANaerospace: per message, signals placed by start bit and length
// in Intel (little-endian) or Motorola (big-endian, DBC "sawtooth" start bit = MSB) order, signed or
// unsigned, physical = raw * scale + offset, with multiplexing (one multiplexor signal selects which
// multiplexed signals the frame carries). The map is usually imported from a DBC file (drivers/can/dbc.hpp).
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <tl/expected.hpp>
#include <vector>

#include "drivers/can/frame.hpp"

namespace hilgate::can {

enum class ByteOrder : std::uint8_t { intel, motorola };  // DBC @1 and @0
enum class MuxRole : std::uint8_t { none, multiplexor, multiplexed };

struct ValueName {
    std::int64_t raw = 0;
    std::string name;
};

struct Signal {
    std::string name;
    std::uint16_t start_bit = 0;  // DBC numbering: bit i of byte b is 8*b + i (i = 0 the LSB)
    std::uint16_t length = 1;     // 1..64
    ByteOrder order = ByteOrder::intel;
    bool is_signed = false;
    double scale = 1.0;
    double offset = 0.0;
    double minimum = 0.0, maximum = 0.0;  // as declared (both 0: no range given)
    std::string unit;
    MuxRole mux = MuxRole::none;
    std::uint32_t mux_value = 0;  // for multiplexed signals: the multiplexor value that selects it
    std::vector<ValueName> value_names;
    const ValueName* name_of(std::int64_t raw) const;
};

struct MessageDef {
    std::uint32_t id = 0;
    bool extended = false;
    std::string name;
    std::uint8_t length = 8;  // bytes
    std::string transmitter;
    std::vector<Signal> signals;
    int multiplexor = -1;  // index into signals, -1 when the message is not multiplexed
    const Signal* signal(std::string_view name) const;
};

struct SignalMap {
    std::vector<MessageDef> messages;
    const MessageDef* find(std::uint32_t id, bool extended) const;
    MessageDef* find(std::uint32_t id, bool extended);
    const MessageDef* find(std::string_view name) const;
};

// The highest byte a signal touches + 1, i.e. the payload length it needs.
std::size_t bytes_needed(const Signal& s);
// The raw field; empty when the frame is too short for it.
std::optional<std::uint64_t> extract_raw(std::span<const std::uint8_t> data, const Signal& s);
// Writes the low `length` bits of raw into the field; false when `data` is too short.
bool insert_raw(std::span<std::uint8_t> data, const Signal& s, std::uint64_t raw);
// The raw field as a signed or unsigned integer per the signal.
std::int64_t to_integer(const Signal& s, std::uint64_t raw);
double to_physical(const Signal& s, std::uint64_t raw);

struct SignalValue {
    double value = 0;
    std::int64_t raw = 0;
    bool present = false;  // false: frame too short, or a multiplexed signal not selected in this frame
};
// Decodes every signal of `message` from `frame` into out[i] (out.size() must be >= signals.size()).
void decode_message(const MessageDef& message, const CanFrame& frame, std::span<SignalValue> out);

enum class EncodeSignalError : std::uint8_t { out_of_range, frame_too_short };
// Rounds (physical - offset) / scale to the nearest raw value and writes it into frame.data.
tl::expected<void, EncodeSignalError> encode_signal(const Signal& s, double physical, CanFrame& frame);

}  // namespace hilgate::can
