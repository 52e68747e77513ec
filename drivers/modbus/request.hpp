#pragma once
// Serving one Modbus request PDU (function code + data) from a register image: function codes 1-6, 15, 16.
// Anything else, or a malformed request, gets the exception the spec prescribes; nothing here can overrun.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/modbus/register_image.hpp"

namespace hilgate::modbus {

inline constexpr std::size_t kMaxPdu = 253;
using PduBuffer = std::array<std::uint8_t, kMaxPdu>;

enum class ExceptionCode : std::uint8_t {
    illegal_function = 1,
    illegal_data_address = 2,
    illegal_data_value = 3,
    server_device_failure = 4,
    acknowledge = 5,
    server_device_busy = 6,
    gateway_path_unavailable = 0x0A,
    gateway_target_failed = 0x0B,
};

struct Reply {
    std::size_t length = 0;  // response PDU bytes in the buffer; 0 = send nothing (empty request)
    bool is_exception = false;
    bool wrote = false;  // a write changed [write_address, write_address + write_count) of write_table
    Table write_table = Table::holding;
    std::uint16_t write_address = 0;
    std::uint16_t write_count = 0;
};

Reply handle_request(std::span<const std::uint8_t> pdu, RegisterImage& image, PduBuffer& out);
// The exception response to `function_code` (the 0x80 bit is set here).
Reply exception_reply(std::uint8_t function_code, ExceptionCode code, PduBuffer& out);

}  // namespace hilgate::modbus
