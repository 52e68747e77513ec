#include "drivers/can/canaerospace.hpp"

#include <bit>
#include <cmath>
#include <cstring>

namespace hilgate::canas {

namespace {
using Kind = TypeLayout::Kind;
constexpr std::array<TypeLayout, 32> kLayouts{{
    {"NODATA", 0, 0, Kind::none},          {"ERROR", 1, 4, Kind::unsigned_int},
    {"FLOAT", 1, 4, Kind::real},           {"LONG", 1, 4, Kind::signed_int},
    {"ULONG", 1, 4, Kind::unsigned_int},   {"BLONG", 1, 4, Kind::bits},
    {"SHORT", 1, 2, Kind::signed_int},     {"USHORT", 1, 2, Kind::unsigned_int},
    {"BSHORT", 1, 2, Kind::bits},          {"CHAR", 1, 1, Kind::signed_int},
    {"UCHAR", 1, 1, Kind::unsigned_int},   {"BCHAR", 1, 1, Kind::bits},
    {"SHORT2", 2, 2, Kind::signed_int},    {"USHORT2", 2, 2, Kind::unsigned_int},
    {"BSHORT2", 2, 2, Kind::bits},         {"CHAR4", 4, 1, Kind::signed_int},
    {"UCHAR4", 4, 1, Kind::unsigned_int},  {"BCHAR4", 4, 1, Kind::bits},
    {"CHAR2", 2, 1, Kind::signed_int},     {"UCHAR2", 2, 1, Kind::unsigned_int},
    {"BCHAR2", 2, 1, Kind::bits},          {"MEMID", 1, 4, Kind::unsigned_int},
    {"CHKSUM", 1, 4, Kind::unsigned_int},  {"ACHAR", 1, 1, Kind::ascii},
    {"ACHAR2", 2, 1, Kind::ascii},         {"ACHAR4", 4, 1, Kind::ascii},
    {"CHAR3", 3, 1, Kind::signed_int},     {"UCHAR3", 3, 1, Kind::unsigned_int},
    {"BCHAR3", 3, 1, Kind::bits},          {"ACHAR3", 3, 1, Kind::ascii},
    {"DOUBLEH", 1, 4, Kind::unsigned_int}, {"DOUBLEL", 1, 4, Kind::unsigned_int},
}};

std::uint32_t read_be(const std::uint8_t* p, int bytes) {
    std::uint32_t v = 0;
    for (int i = 0; i < bytes; ++i) v = v << 8 | p[i];
    return v;
}
void write_be(std::uint8_t* p, int bytes, std::uint32_t v) {
    for (int i = bytes - 1; i >= 0; --i, v >>= 8) p[i] = static_cast<std::uint8_t>(v & 0xFF);
}
double element_value(const TypeLayout& l, std::uint32_t raw) {
    if (l.kind == Kind::real) return std::bit_cast<float>(raw);
    if (l.kind != Kind::signed_int) return raw;
    const int shift = 32 - 8 * l.element_bytes;  // sign-extend from the element's width
    return static_cast<std::int32_t>(raw << shift) >> shift;
}
tl::expected<std::uint32_t, DecodeError> element_raw(const TypeLayout& l, double v) {
    if (!std::isfinite(v)) return tl::unexpected(DecodeError::bad_value);
    if (l.kind == Kind::real) return std::bit_cast<std::uint32_t>(static_cast<float>(v));
    const double r = std::nearbyint(v);
    const int bits = 8 * l.element_bytes;
    const double lo = l.kind == Kind::signed_int ? -std::ldexp(1.0, bits - 1) : 0.0;
    const double hi = l.kind == Kind::signed_int ? std::ldexp(1.0, bits - 1) - 1 : std::ldexp(1.0, bits) - 1;
    if (r < lo || r > hi) return tl::unexpected(DecodeError::bad_value);
    const auto as_int = static_cast<std::int64_t>(r);
    const std::uint32_t mask = bits == 32 ? 0xFFFFFFFFu : ((1u << bits) - 1u);
    return static_cast<std::uint32_t>(as_int) & mask;
}
}  // namespace

std::optional<TypeLayout> layout_of(std::uint8_t data_type) {
    if (data_type >= kLayouts.size()) return std::nullopt;
    return kLayouts[data_type];
}

std::string_view to_string(DecodeError e) {
    switch (e) {
        case DecodeError::not_standard_id:
            return "CANaerospace uses 11-bit identifiers";
        case DecodeError::remote_frame:
            return "remote frame";
        case DecodeError::fd_frame:
            return "CAN FD frame (CANaerospace is classic CAN only)";
        case DecodeError::too_short:
            return "frame shorter than its data type needs";
        case DecodeError::unknown_type:
            return "reserved or user-defined data type";
        case DecodeError::bad_value:
            return "value does not fit the data type";
    }
    return "unknown error";
}

tl::expected<Message, DecodeError> parse(const can::CanFrame& frame) {
    if (frame.extended || frame.error) return tl::unexpected(DecodeError::not_standard_id);
    if (frame.rtr) return tl::unexpected(DecodeError::remote_frame);
    if (frame.fd) return tl::unexpected(DecodeError::fd_frame);
    if (frame.len < 4) return tl::unexpected(DecodeError::too_short);
    Message m;
    m.id = static_cast<std::uint16_t>(frame.id & can::kStandardIdMask);
    m.node_id = frame.data[0];
    m.data_type = frame.data[1];
    m.service_code = frame.data[2];
    m.message_code = frame.data[3];
    const auto layout = layout_of(m.data_type);
    const int available = std::min<int>(frame.len - 4, 4);
    const int needed = layout ? layout->data_bytes() : available;
    if (available < needed) return tl::unexpected(DecodeError::too_short);
    m.data_len = static_cast<std::uint8_t>(needed);
    std::memcpy(m.data.data(), frame.data.data() + 4, static_cast<std::size_t>(needed));
    return m;
}

tl::expected<Value, DecodeError> value_of(const Message& m) {
    const auto layout = layout_of(m.data_type);
    if (!layout) return tl::unexpected(DecodeError::unknown_type);
    if (m.data_len < layout->data_bytes()) return tl::unexpected(DecodeError::too_short);
    Value v{static_cast<DataType>(m.data_type), layout->count, {}};
    for (int i = 0; i < layout->count; ++i)
        v.element[static_cast<std::size_t>(i)] =
            element_value(*layout, read_be(m.data.data() + i * layout->element_bytes, layout->element_bytes));
    return v;
}

can::CanFrame to_frame(const Message& m) {
    can::CanFrame f;
    f.id = m.id & can::kStandardIdMask;
    f.len = static_cast<std::uint8_t>(4 + std::min<int>(m.data_len, 4));
    f.data[0] = m.node_id;
    f.data[1] = m.data_type;
    f.data[2] = m.service_code;
    f.data[3] = m.message_code;
    std::memcpy(f.data.data() + 4, m.data.data(), std::min<std::size_t>(m.data_len, 4));
    return f;
}

tl::expected<Message, DecodeError> make_message(std::uint16_t id, std::uint8_t node_id, DataType type,
                                                std::uint8_t service_code, std::uint8_t message_code,
                                                std::span<const double> elements) {
    const auto layout = layout_of(static_cast<std::uint8_t>(type));
    if (!layout || elements.size() != layout->count) return tl::unexpected(DecodeError::bad_value);
    if (id > can::kStandardIdMask) return tl::unexpected(DecodeError::not_standard_id);
    Message m{id, node_id, static_cast<std::uint8_t>(type), service_code, message_code, layout->data_bytes(),
              {}};
    for (std::size_t i = 0; i < elements.size(); ++i) {
        auto raw = element_raw(*layout, elements[i]);
        if (!raw) return tl::unexpected(raw.error());
        write_be(m.data.data() + i * layout->element_bytes, layout->element_bytes, *raw);
    }
    return m;
}

MessageCodeChecker::Verdict MessageCodeChecker::check(std::uint16_t id, std::uint8_t code) {
    const std::size_t i = id & 0x7FF;
    const std::int16_t last = last_[i];
    last_[i] = code;
    if (last < 0) return Verdict::first;
    if (code == last) {
        ++repeated_[i];
        ++total_repeated_;
        return Verdict::repeated;
    }
    const unsigned gap = static_cast<std::uint8_t>(code - last - 1);  // frames missing between the two
    if (gap == 0) return Verdict::in_sequence;
    lost_[i] += gap;
    total_lost_ += gap;
    return Verdict::lost;
}

IdRange range_of(std::uint16_t id) {
    if (id <= 127) return IdRange::emergency_event;
    if (id <= 199) return IdRange::node_service_high;
    if (id <= 299) return IdRange::user_defined_high;
    if (id <= 1799) return IdRange::normal_operation;
    if (id <= 1899) return IdRange::user_defined_low;
    if (id <= 1999) return IdRange::debug_service;
    return IdRange::node_service_low;
}

std::string_view to_string(IdRange r) {
    switch (r) {
        case IdRange::emergency_event:
            return "emergency event";
        case IdRange::node_service_high:
            return "node service (high)";
        case IdRange::user_defined_high:
            return "user-defined (high)";
        case IdRange::normal_operation:
            return "normal operation";
        case IdRange::user_defined_low:
            return "user-defined (low)";
        case IdRange::debug_service:
            return "debug service";
        case IdRange::node_service_low:
            return "node service (low)";
    }
    return "unknown";
}

}  // namespace hilgate::canas
