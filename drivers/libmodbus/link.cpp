#include "drivers/libmodbus/link.hpp"

#include <modbus/modbus.h>
#include <cerrno>

namespace hilgate::modbus {

std::string describe(const Link& link) {
    if (const auto* tcp = std::get_if<TcpEndpoint>(&link))
        return "tcp:" + tcp->host + ":" + std::to_string(tcp->port);
    const auto& s = std::get<SerialLine>(link);
    return "rtu:" + s.device + "@" + std::to_string(s.baud) + "/" + std::to_string(s.data_bits) + s.parity +
           std::to_string(s.stop_bits);
}

tl::expected<modbus_t*, std::string> new_context(const Link& link) {
    modbus_t* ctx = nullptr;
    if (const auto* tcp = std::get_if<TcpEndpoint>(&link)) {
        ctx = modbus_new_tcp(tcp->host.c_str(), tcp->port);
    } else {
        const auto& s = std::get<SerialLine>(link);
        ctx = modbus_new_rtu(s.device.c_str(), s.baud, s.parity, s.data_bits, s.stop_bits);
    }
    if (!ctx) return tl::unexpected(describe(link) + ": " + modbus_strerror(errno));
    return ctx;
}

tl::expected<void, std::string> apply_serial_mode(modbus_t* ctx, const Link& link) {
    const auto* s = std::get_if<SerialLine>(&link);
    if (!s || !s->rs485) return {};
    if (modbus_rtu_set_serial_mode(ctx, MODBUS_RTU_RS485) != 0)
        return tl::unexpected(describe(link) + ": RS-485 mode: " + modbus_strerror(errno));
    return {};
}

Failure classify(int err) {
    if (err > MODBUS_ENOBASE && err <= MODBUS_ENOBASE + MODBUS_EXCEPTION_GATEWAY_TARGET) return Failure::exception;
    if (err == ETIMEDOUT) return Failure::timeout;
    if (err == EMBBADCRC) return Failure::crc;
    if (err == ECONNRESET || err == EPIPE || err == ECONNREFUSED || err == ENOTCONN || err == EBADF || err == EIO)
        return Failure::link_down;
    return Failure::other;
}

int exception_code(int err) { return err - MODBUS_ENOBASE; }

}  // namespace hilgate::modbus
