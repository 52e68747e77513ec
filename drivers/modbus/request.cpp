#include "drivers/modbus/request.hpp"

namespace hilgate::modbus {

namespace {

std::uint16_t be16(std::span<const std::uint8_t> p, std::size_t at) {
    return static_cast<std::uint16_t>(p[at] << 8 | p[at + 1]);
}
void put16(PduBuffer& out, std::size_t at, std::uint16_t v) {
    out[at] = static_cast<std::uint8_t>(v >> 8);
    out[at + 1] = static_cast<std::uint8_t>(v);
}

Reply read_bits(std::span<const std::uint8_t> pdu, const TableImage& table, PduBuffer& out) {
    const std::uint8_t fc = pdu[0];
    if (pdu.size() != 5) return exception_reply(fc, ExceptionCode::illegal_data_value, out);
    const std::uint16_t address = be16(pdu, 1), count = be16(pdu, 3);
    if (count < 1 || count > 2000) return exception_reply(fc, ExceptionCode::illegal_data_value, out);
    if (!table.holds(address, count)) return exception_reply(fc, ExceptionCode::illegal_data_address, out);
    const std::size_t bytes = (count + 7u) / 8u;
    out[0] = fc;
    out[1] = static_cast<std::uint8_t>(bytes);
    for (std::size_t i = 0; i < bytes; ++i) out[2 + i] = 0;
    const auto bits = table.at(address, count);
    for (std::size_t i = 0; i < count; ++i)
        if (bits[i]) out[2 + i / 8] = static_cast<std::uint8_t>(out[2 + i / 8] | 1u << (i % 8));
    return Reply{2 + bytes};
}

Reply read_registers(std::span<const std::uint8_t> pdu, const TableImage& table, PduBuffer& out) {
    const std::uint8_t fc = pdu[0];
    if (pdu.size() != 5) return exception_reply(fc, ExceptionCode::illegal_data_value, out);
    const std::uint16_t address = be16(pdu, 1), count = be16(pdu, 3);
    if (count < 1 || count > 125) return exception_reply(fc, ExceptionCode::illegal_data_value, out);
    if (!table.holds(address, count)) return exception_reply(fc, ExceptionCode::illegal_data_address, out);
    out[0] = fc;
    out[1] = static_cast<std::uint8_t>(2 * count);
    const auto regs = table.at(address, count);
    for (std::size_t i = 0; i < count; ++i) put16(out, 2 + 2 * i, regs[i]);
    return Reply{2 + 2u * count};
}

Reply echo_write(std::span<const std::uint8_t> pdu, Table t, std::uint16_t address, std::uint16_t count,
                 PduBuffer& out) {
    for (std::size_t i = 0; i < 5; ++i) out[i] = pdu[i];
    return Reply{5, false, true, t, address, count};
}

Reply write_single(std::span<const std::uint8_t> pdu, RegisterImage& image, PduBuffer& out) {
    const std::uint8_t fc = pdu[0];
    if (pdu.size() != 5) return exception_reply(fc, ExceptionCode::illegal_data_value, out);
    const std::uint16_t address = be16(pdu, 1), value = be16(pdu, 3);
    const Table t = fc == 5 ? Table::coil : Table::holding;
    if (fc == 5 && value != 0x0000 && value != 0xFF00)
        return exception_reply(fc, ExceptionCode::illegal_data_value, out);
    auto& table = image.table(t);
    if (!table.holds(address, 1)) return exception_reply(fc, ExceptionCode::illegal_data_address, out);
    table.at(address, 1)[0] = fc == 5 ? (value == 0xFF00 ? 1 : 0) : value;
    return echo_write(pdu, t, address, 1, out);
}

Reply write_multiple(std::span<const std::uint8_t> pdu, RegisterImage& image, PduBuffer& out) {
    const std::uint8_t fc = pdu[0];
    if (pdu.size() < 6) return exception_reply(fc, ExceptionCode::illegal_data_value, out);
    const std::uint16_t address = be16(pdu, 1), count = be16(pdu, 3);
    const std::size_t byte_count = pdu[5];
    const bool coils = fc == 15;
    const std::size_t limit = coils ? 1968 : 123;
    const std::size_t expected_bytes = coils ? (count + 7u) / 8u : 2u * count;
    if (count < 1 || count > limit || byte_count != expected_bytes || pdu.size() != 6 + byte_count)
        return exception_reply(fc, ExceptionCode::illegal_data_value, out);
    const Table t = coils ? Table::coil : Table::holding;
    auto& table = image.table(t);
    if (!table.holds(address, count)) return exception_reply(fc, ExceptionCode::illegal_data_address, out);
    auto dest = table.at(address, count);
    for (std::size_t i = 0; i < count; ++i)
        dest[i] = coils ? (pdu[6 + i / 8] >> (i % 8)) & 1u : be16(pdu, 6 + 2 * i);
    for (std::size_t i = 0; i < 5; ++i) out[i] = pdu[i];
    return Reply{5, false, true, t, address, count};
}

}  // namespace

Reply exception_reply(std::uint8_t function_code, ExceptionCode code, PduBuffer& out) {
    out[0] = static_cast<std::uint8_t>(function_code | 0x80u);
    out[1] = static_cast<std::uint8_t>(code);
    return Reply{2, true};
}

Reply handle_request(std::span<const std::uint8_t> pdu, RegisterImage& image, PduBuffer& out) {
    if (pdu.empty()) return Reply{};
    switch (pdu[0]) {
        case 1:
            return read_bits(pdu, image.coils, out);
        case 2:
            return read_bits(pdu, image.discretes, out);
        case 3:
            return read_registers(pdu, image.holdings, out);
        case 4:
            return read_registers(pdu, image.inputs, out);
        case 5:
        case 6:
            return write_single(pdu, image, out);
        case 15:
        case 16:
            return write_multiple(pdu, image, out);
        default:
            // An exception response to an exception function code would be ambiguous; clamp to 7 bits.
            return exception_reply(pdu[0] & 0x7Fu, ExceptionCode::illegal_function, out);
    }
}

}  // namespace hilgate::modbus
