#include "drivers/gpiod/gpio_backend.hpp"

namespace hilgate::gpio {

std::string_view to_string(Edge edge) {
    switch (edge) {
        case Edge::none:
            return "none";
        case Edge::rising:
            return "rising";
        case Edge::falling:
            return "falling";
        case Edge::both:
            return "both";
    }
    return "?";
}

std::string_view to_string(Bias bias) {
    switch (bias) {
        case Bias::as_is:
            return "as-is";
        case Bias::disable:
            return "disable";
        case Bias::pull_up:
            return "pull-up";
        case Bias::pull_down:
            return "pull-down";
    }
    return "?";
}

std::string_view to_string(GpioErrc code) {
    switch (code) {
        case GpioErrc::no_chips:
            return "no_chips";
        case GpioErrc::chip_not_found:
            return "chip_not_found";
        case GpioErrc::not_a_chip:
            return "not_a_chip";
        case GpioErrc::permission_denied:
            return "permission_denied";
        case GpioErrc::line_not_found:
            return "line_not_found";
        case GpioErrc::line_busy:
            return "line_busy";
        case GpioErrc::not_supported:
            return "not_supported";
        case GpioErrc::invalid_argument:
            return "invalid_argument";
        case GpioErrc::io:
            return "io";
    }
    return "?";
}

}  // namespace hilgate::gpio
