#pragma once
// CANaerospace (Stock Flight Systems, spec 1.7): the 11-bit CAN id is the parameter id; the payload is
// byte 0 node id, byte 1 data type, byte 2 service code, byte 3 message code (a rolling counter per id), then
// up to 4 data bytes, big-endian. Pure functions; errors are values.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <tl/expected.hpp>

#include "drivers/can/frame.hpp"

namespace hilgate::canas {

enum class DataType : std::uint8_t {
    nodata = 0,
    error = 1,
    float_ = 2,
    long_ = 3,
    ulong = 4,
    blong = 5,
    short_ = 6,
    ushort = 7,
    bshort = 8,
    char_ = 9,
    uchar = 10,
    bchar = 11,
    short2 = 12,
    ushort2 = 13,
    bshort2 = 14,
    char4 = 15,
    uchar4 = 16,
    bchar4 = 17,
    char2 = 18,
    uchar2 = 19,
    bchar2 = 20,
    memid = 21,
    chksum = 22,
    achar = 23,
    achar2 = 24,
    achar4 = 25,
    char3 = 26,
    uchar3 = 27,
    bchar3 = 28,
    achar3 = 29,
    doubleh = 30,
    doublel = 31,
};
inline constexpr std::uint8_t kFirstUserDefinedType = 100;  // 32..99 reserved, 100..255 user-defined

// How a type lays out its data bytes: `count` elements of `element_bytes` each.
struct TypeLayout {
    std::string_view name;  // "FLOAT", "SHORT2", ... as the spec writes it
    std::uint8_t count = 0;
    std::uint8_t element_bytes = 0;
    enum class Kind : std::uint8_t { none, real, signed_int, unsigned_int, bits, ascii } kind = Kind::none;
    std::uint8_t data_bytes() const { return static_cast<std::uint8_t>(count * element_bytes); }
};
// Empty for reserved and user-defined types.
std::optional<TypeLayout> layout_of(std::uint8_t data_type);

enum class DecodeError : std::uint8_t {
    not_standard_id,  // CANaerospace uses 11-bit ids only
    remote_frame,
    fd_frame,      // CANaerospace is defined on classic CAN 2.0A only
    too_short,     // fewer than 4 header bytes, or fewer data bytes than the type needs
    unknown_type,  // reserved or user-defined data type: the header is valid, the value is not decodable
    bad_value,     // encode: value out of range or not finite for the type
};
std::string_view to_string(DecodeError e);

struct Message {
    std::uint16_t id = 0;  // parameter id, 0..2047
    std::uint8_t node_id = 0;
    std::uint8_t data_type = 0;
    std::uint8_t service_code = 0;
    std::uint8_t message_code = 0;
    std::uint8_t data_len = 0;  // bytes after the header (0..4)
    std::array<std::uint8_t, 4> data{};
};

// Each element as a number: FLOAT as float, integers exactly, bit fields and MEMID/CHKSUM/DOUBLEH/DOUBLEL as
// their unsigned raw value, ACHAR as character codes.
struct Value {
    DataType type = DataType::nodata;
    std::uint8_t count = 0;
    std::array<double, 4> element{};
};

tl::expected<Message, DecodeError> parse(const can::CanFrame& frame);
tl::expected<Value, DecodeError> value_of(const Message& message);
can::CanFrame to_frame(const Message& message);

// Builds a message of `type` from numbers (one per element); integers round to nearest and must fit.
tl::expected<Message, DecodeError> make_message(std::uint16_t id, std::uint8_t node_id, DataType type,
                                                std::uint8_t service_code, std::uint8_t message_code,
                                                std::span<const double> elements);

// Checks the rolling message code per parameter id (one transmitter per id, as the spec assigns them).
class MessageCodeChecker {
  public:
    enum class Verdict : std::uint8_t { first, in_sequence, repeated, lost };
    Verdict check(std::uint16_t id, std::uint8_t message_code);
    std::uint64_t lost(std::uint16_t id) const { return lost_[id & 0x7FF]; }
    std::uint64_t repeated(std::uint16_t id) const { return repeated_[id & 0x7FF]; }
    std::uint64_t total_lost() const { return total_lost_; }
    std::uint64_t total_repeated() const { return total_repeated_; }

  private:
    std::array<std::int16_t, 2048> last_ = make_unseen();
    std::array<std::uint32_t, 2048> lost_{};
    std::array<std::uint32_t, 2048> repeated_{};
    std::uint64_t total_lost_ = 0, total_repeated_ = 0;
    static std::array<std::int16_t, 2048> make_unseen() {
        std::array<std::int16_t, 2048> a{};
        a.fill(-1);
        return a;
    }
};

// The spec's identifier ranges.
enum class IdRange : std::uint8_t {
    emergency_event,
    node_service_high,
    user_defined_high,
    normal_operation,
    user_defined_low,
    debug_service,
    node_service_low
};
IdRange range_of(std::uint16_t id);
std::string_view to_string(IdRange r);

// One row of the standard identifier table: name, the unit on the bus, and the factor to SI.
struct Parameter {
    std::uint16_t id;
    std::string_view name;  // snake_case, as hilgate names parameters
    std::string_view unit;  // as the spec defines it on the bus
    double to_si;           // value_si = value * to_si (angles stay in degrees, as everywhere in hilgate)
    std::string_view si_unit;
};
std::span<const Parameter> standard_parameters();
const Parameter* find_parameter(std::uint16_t id);

}  // namespace hilgate::canas
