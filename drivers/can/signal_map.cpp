#include "drivers/can/signal_map.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace hilgate::can {

const ValueName* Signal::name_of(std::int64_t raw) const {
    for (const auto& v : value_names)
        if (v.raw == raw) return &v;
    return nullptr;
}

const MessageDef* SignalMap::find(std::uint32_t id, bool extended) const {
    for (const auto& m : messages)
        if (m.id == id && m.extended == extended) return &m;
    return nullptr;
}
MessageDef* SignalMap::find(std::uint32_t id, bool extended) {
    return const_cast<MessageDef*>(std::as_const(*this).find(id, extended));
}
const MessageDef* SignalMap::find(std::string_view name) const {
    for (const auto& m : messages)
        if (m.name == name) return &m;
    return nullptr;
}
const Signal* MessageDef::signal(std::string_view name) const {
    for (const auto& s : signals)
        if (s.name == name) return &s;
    return nullptr;
}

namespace {
// Walks the signal's bits from its LSB to its MSB, calling f(bit_index_in_raw, absolute_bit_position).
template <typename F>
void for_each_bit(const Signal& s, F&& f) {
    if (s.order == ByteOrder::intel) {
        for (unsigned i = 0; i < s.length; ++i) f(i, s.start_bit + i);
        return;
    }
    // Motorola: start_bit is the MSB; moving towards the LSB goes down within a byte, then to the next byte's
    // bit 7.
    unsigned pos = s.start_bit;
    for (unsigned i = s.length; i-- > 0;) {
        f(i, pos);
        pos = (pos % 8 == 0) ? pos + 15 : pos - 1;
    }
}
}  // namespace

std::size_t bytes_needed(const Signal& s) {
    unsigned highest = 0;
    for_each_bit(s, [&](unsigned, unsigned pos) { highest = std::max(highest, pos); });
    return highest / 8 + 1;
}

std::optional<std::uint64_t> extract_raw(std::span<const std::uint8_t> data, const Signal& s) {
    if (s.length == 0 || s.length > 64 || bytes_needed(s) > data.size()) return std::nullopt;
    std::uint64_t raw = 0;
    for_each_bit(s, [&](unsigned i, unsigned pos) {
        raw |= static_cast<std::uint64_t>((data[pos / 8] >> (pos % 8)) & 1u) << i;
    });
    return raw;
}

bool insert_raw(std::span<std::uint8_t> data, const Signal& s, std::uint64_t raw) {
    if (s.length == 0 || s.length > 64 || bytes_needed(s) > data.size()) return false;
    for_each_bit(s, [&](unsigned i, unsigned pos) {
        const auto bit = static_cast<std::uint8_t>(1u << (pos % 8));
        if ((raw >> i) & 1u)
            data[pos / 8] = static_cast<std::uint8_t>(data[pos / 8] | bit);
        else
            data[pos / 8] = static_cast<std::uint8_t>(data[pos / 8] & ~bit);
    });
    return true;
}

std::int64_t to_integer(const Signal& s, std::uint64_t raw) {
    if (!s.is_signed || s.length >= 64) return static_cast<std::int64_t>(raw);
    const std::uint64_t sign = 1ull << (s.length - 1);
    return (raw & sign) ? static_cast<std::int64_t>(raw | ~((sign << 1) - 1))
                        : static_cast<std::int64_t>(raw);
}

double to_physical(const Signal& s, std::uint64_t raw) {
    const double n = s.is_signed ? static_cast<double>(to_integer(s, raw)) : static_cast<double>(raw);
    return n * s.scale + s.offset;
}

void decode_message(const MessageDef& m, const CanFrame& frame, std::span<SignalValue> out) {
    const std::span<const std::uint8_t> data(frame.data.data(), frame.len);
    std::optional<std::uint64_t> selector;
    if (m.multiplexor >= 0) selector = extract_raw(data, m.signals[static_cast<std::size_t>(m.multiplexor)]);
    for (std::size_t i = 0; i < m.signals.size() && i < out.size(); ++i) {
        const Signal& s = m.signals[i];
        out[i] = SignalValue{};
        if (s.mux == MuxRole::multiplexed && (!selector || *selector != s.mux_value)) continue;
        const auto raw = extract_raw(data, s);
        if (!raw) continue;
        out[i] = SignalValue{to_physical(s, *raw), to_integer(s, *raw), true};
    }
}

tl::expected<void, EncodeSignalError> encode_signal(const Signal& s, double physical, CanFrame& frame) {
    if (s.scale == 0 || !std::isfinite(physical)) return tl::unexpected(EncodeSignalError::out_of_range);
    const double n = std::nearbyint((physical - s.offset) / s.scale);
    const int bits = std::min<int>(s.length, 63);
    const double lo = s.is_signed ? -std::ldexp(1.0, bits - 1) : 0.0;
    const double hi = s.is_signed ? std::ldexp(1.0, bits - 1) - 1 : std::ldexp(1.0, bits) - 1;
    if (n < lo || n > hi) return tl::unexpected(EncodeSignalError::out_of_range);
    const auto raw = static_cast<std::uint64_t>(static_cast<std::int64_t>(n));
    const std::size_t max_len = frame.fd ? kFdMaxLen : kClassicMaxLen;
    if (bytes_needed(s) > max_len) return tl::unexpected(EncodeSignalError::frame_too_short);
    frame.len = static_cast<std::uint8_t>(std::max<std::size_t>(frame.len, bytes_needed(s)));
    insert_raw(std::span<std::uint8_t>(frame.data.data(), frame.len), s, raw);
    return {};
}

}  // namespace hilgate::can
