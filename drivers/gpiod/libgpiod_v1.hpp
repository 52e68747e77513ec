#pragma once
// The GPIO backend on libgpiod 1.6 (Debian 12's v1 API: gpiod_chip_open, gpiod_chip_get_line,
// gpiod_line_request). Chips are found by scanning `dev_dir` for gpiochipN, so tests can point it at a
// directory of their own.
#include <memory>
#include <string>
#include <string_view>

#include "drivers/gpiod/gpio_backend.hpp"

namespace hilgate::gpio {

std::unique_ptr<GpioBackend> make_libgpiod_v1_backend(std::string dev_dir = "/dev");

// The libgpiod library version at run time ("1.6.3").
std::string_view libgpiod_version();

// GPIOD_LINE_REQUEST_FLAG_* bits for these settings (exposed so the mapping is tested).
int v1_request_flags(bool active_low, Bias bias, Drive drive);

}  // namespace hilgate::gpio
