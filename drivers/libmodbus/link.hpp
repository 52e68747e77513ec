#pragma once
// Where a Modbus peer is: a TCP endpoint or a serial line (a real port or a pty), as plain settings structs.
#include <cstdint>
#include <string>
#include <variant>

#include <tl/expected.hpp>

typedef struct _modbus modbus_t;  // NOLINT: libmodbus's own name

namespace hilgate::modbus {

struct TcpEndpoint {
    std::string host = "127.0.0.1";
    int port = 502;
};

struct SerialLine {
    std::string device;  // /dev/ttyUSB0, /dev/pts/N or a symlink to either
    int baud = 19200;
    char parity = 'E';  // 'N', 'E' or 'O'; Modbus RTU's default is even parity
    int data_bits = 8;
    int stop_bits = 1;
    bool rs485 = false;  // TIOCSRS485 via libmodbus; USB adapters switch direction themselves and refuse it
};

using Link = std::variant<TcpEndpoint, SerialLine>;

std::string describe(const Link& link);  // "tcp:127.0.0.1:502" or "rtu:/dev/pts/3@19200/8E1"

// A libmodbus context for the link, not yet connected. Errors are libmodbus's own text.
tl::expected<modbus_t*, std::string> new_context(const Link& link);
// Applies the RS-485 mode after modbus_connect (it needs the open fd).
tl::expected<void, std::string> apply_serial_mode(modbus_t* ctx, const Link& link);

// How a failed libmodbus request failed, from its errno: an exception response (the code is errno -
// MODBUS_ENOBASE), no answer in time, a bad CRC, the link gone (reconnect), or another malformed reply.
enum class Failure : std::uint8_t { exception, timeout, crc, link_down, other };
Failure classify(int err);
int exception_code(int err);  // with Failure::exception: 1 illegal function, 2 illegal data address, ...

}  // namespace hilgate::modbus
