#pragma once
// Text forms of GPIO settings, shared by the CLI and the configuration: "CHIP:LINE" references, LINE=VALUE
// assignments, edge / bias / drive names and durations ("5ms", "0.2s"). Errors are one-line messages.
#include <chrono>
#include <string>
#include <string_view>
#include <tl/expected.hpp>

#include "drivers/gpiod/gpio_backend.hpp"

namespace hilgate::gpio {

// A line on a chip, as the user names them: chip by name, label, path or number; line by name or offset.
struct LineRef {
    std::string chip;
    std::string line;
};

struct LineAssignment {
    std::string line;
    int value = 0;
};

template <typename T>
using Parsed = tl::expected<T, std::string>;

Parsed<LineRef> parse_line_ref(std::string_view text);           // "gpiochip0:17", "pinctrl-bcm2711:GPIO17"
Parsed<LineAssignment> parse_assignment(std::string_view text);  // "17=1", "relay=off"
Parsed<int> parse_line_value(std::string_view text);             // 0 1 off on inactive active
Parsed<Edge> parse_edge(std::string_view text);                  // none rising falling both
Parsed<Bias> parse_bias(std::string_view text);                  // as-is disable pull-up pull-down
Parsed<Drive> parse_drive(std::string_view text);                // push-pull open-drain open-source
// A non-negative duration with a unit: ns us ms s (e.g. "5ms", "0.25s"); a bare number takes `bare_unit`.
Parsed<std::chrono::nanoseconds> parse_duration(
    std::string_view text, std::chrono::nanoseconds bare_unit = std::chrono::milliseconds(1));

}  // namespace hilgate::gpio
