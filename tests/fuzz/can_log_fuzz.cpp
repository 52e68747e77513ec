// Fuzzes the candump log parser line by line; every parsed frame must format and parse back the same.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "drivers/can/candump_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::string_view text(reinterpret_cast<const char*>(data), size);
    while (!text.empty()) {
        const auto nl = text.find('\n');
        const auto line = text.substr(0, nl);
        text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
        const auto r = hilgate::can::parse_log_line(line);
        if (!r || !*r) continue;
        hilgate::can::LogLineBuffer buf;
        const auto again =
            hilgate::can::parse_log_line(hilgate::can::format_log_line((*r)->frame, (*r)->interface, buf));
        if (!again || !*again || !hilgate::can::same_on_wire((*again)->frame, (*r)->frame)) __builtin_trap();
    }
    return 0;
}
