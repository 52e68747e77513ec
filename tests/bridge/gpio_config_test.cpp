#include <doctest/doctest.h>

#include <string>

#include "bridge/config/config_error.hpp"
#include "bridge/gpio/gpio_config.hpp"

using namespace hilgate::gpio;
using namespace std::chrono_literals;

namespace {

GpioConfig read(std::string_view text) {
    const toml::table root = toml::parse(text, std::string_view{"bench.toml"});
    return read_gpio_config(*root["gpio"].as_table());
}

std::string error_of(std::string_view text) {
    try {
        read(text);
    } catch (const hilgate::config::ConfigError& e) {
        return e.what();
    }
    return "no error";
}

}  // namespace

TEST_CASE("gpio config: inputs, outputs and pulses from [gpio]") {
    const auto config = read(R"(
[gpio]
consumer = "bench-a"
[[gpio.input]]
parameter = "wow"
line = "gpiochip0:WOW"
active_low = true
bias = "pull-up"
debounce = "5ms"
triggers = { touchdown = "rising", liftoff = "falling" }
[[gpio.output]]
name = "adc_relay"
line = "pinctrl-bcm2711:17"
rest = 1
follow_faults = ["adc_power_loss"]
[[gpio.output]]
name = "fault_lamp"
line = "gpiochip0:LAMP"
any_fault = true
active_low = true
drive = "open-drain"
[[gpio.pulse]]
name = "sync"
line = "gpiochip0:SYNC"
rate_hz = 1
width = "100ms"
suppress_faults = ["sync_loss"]
)");
    CHECK(config.consumer == "bench-a");
    REQUIRE(config.inputs.size() == 1);
    const auto& wow = config.inputs[0];
    CHECK(wow.parameter == "wow");
    CHECK(wow.line.chip == "gpiochip0");
    CHECK(wow.line.line == "WOW");
    CHECK(wow.active_low);
    CHECK(wow.bias == Bias::pull_up);
    CHECK(wow.debounce == 5ms);
    REQUIRE(wow.triggers.size() == 2);
    auto edge_of = [&](std::string_view name) {  // a TOML table keeps no order
        for (const auto& t : wow.triggers)
            if (t.name == name) return t.edge;
        return Edge::none;
    };
    CHECK(edge_of("touchdown") == Edge::rising);
    CHECK(edge_of("liftoff") == Edge::falling);
    REQUIRE(config.outputs.size() == 2);
    CHECK(config.outputs[0].rest_level == 1);
    CHECK(config.outputs[0].line.chip == "pinctrl-bcm2711");
    CHECK(config.outputs[0].follow_faults == std::vector<std::string>{"adc_power_loss"});
    CHECK_FALSE(config.outputs[0].any_fault);
    CHECK(config.outputs[1].any_fault);
    CHECK(config.outputs[1].drive == Drive::open_drain);
    REQUIRE(config.pulses.size() == 1);
    CHECK(config.pulses[0].rate_hz == 1.0);
    CHECK(config.pulses[0].width == 100ms);
    CHECK(config.pulses[0].suppress_faults == std::vector<std::string>{"sync_loss"});
}

TEST_CASE("gpio config: errors carry file:line of the offending key") {
    CHECK(error_of("[gpio]\n[[gpio.input]]\nparameter = \"wow\"\nline = \"WOW\"\n")
              .starts_with("bench.toml:4: "));
    CHECK(error_of("[gpio]\n[[gpio.input]]\nparameter = \"wow\"\nline = \"c:1\"\nbias = \"up\"\n")
              .starts_with("bench.toml:5: unknown bias 'up'"));
    CHECK(
        error_of("[gpio]\n[[gpio.input]]\nparameter = \"wow\"\nline = \"c:1\"\ntriggers = { t = \"none\" }\n")
            .starts_with("bench.toml:5: "));
    CHECK(error_of("[gpio]\n[[gpio.output]]\nname = \"r\"\nline = \"c:1\"\nrest = 2\n")
              .starts_with("bench.toml:5: 'rest' must be 0 or 1"));
    CHECK(error_of("[gpio]\n[[gpio.pulse]]\nname = \"s\"\nline = \"c:1\"\nrate_hz = 10\nwidth = \"100ms\"\n")
              .find("pulse width") != std::string::npos);
    CHECK(error_of("[gpio]\n[[gpio.pulse]]\nname = \"s\"\nline = \"c:1\"\nrate_hz = 10\n")
              .find("needs 'width'") != std::string::npos);
    CHECK(error_of("[gpio]\n[[gpio.input]]\nparameter = \"a\"\nline = \"c:1\"\n"
                   "[[gpio.output]]\nname = \"b\"\nline = \"c:1\"\n")
              .starts_with("bench.toml:5: line c:1 is configured twice"));
    CHECK(error_of("[gpio]\n[[gpio.input]]\nparameter = \"a\"\nline = \"c:1\"\nspeed = 3\n")
              .starts_with("bench.toml:5: unknown key 'speed'"));
}
