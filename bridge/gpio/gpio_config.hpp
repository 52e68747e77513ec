#pragma once
// The [gpio] section of a bench configuration, read into GpioConfig; errors are ConfigError `file:line`.
//
//   [gpio]
//   consumer = "hilgate"                        # optional
//   [[gpio.input]]
//   parameter = "wow"
//   line = "gpiochip0:WOW"                      # CHIP:LINE, chip by name/label/path/number, line by
//   name/offset active_low = true                           # optional, default false bias = "pull-up" #
//   optional: as-is disable pull-up pull-down debounce = "5ms"                            # optional, default
//   0 triggers = { touchdown = "rising", liftoff = "falling" }   # optional: name = rising|falling|both
//   [[gpio.output]]
//   name = "adc_relay"
//   line = "gpiochip0:ADC_POWER"
//   rest = 1                                    # level at rest, default 0; a bound fault drives the other
//   follow_faults = ["adc_power_loss"]          # optional
//   any_fault = false                           # optional: follow every fault (a "fault active" lamp)
//   active_low = false                          # optional
//   drive = "push-pull"                         # optional: push-pull open-drain open-source
//   [[gpio.pulse]]
//   name = "sync"
//   line = "gpiochip0:SYNC"
//   rate_hz = 1.0
//   width = "100ms"
//   active_low = false                          # optional
//   suppress_faults = ["sync_loss"]             # optional
#include <toml++/toml.h>

#include "bridge/gpio/gpio_io.hpp"

namespace hilgate::gpio {

// `gpio` is the [gpio] table. Also refuses duplicate names and a line claimed twice.
GpioConfig read_gpio_config(const toml::table& gpio);

}  // namespace hilgate::gpio
