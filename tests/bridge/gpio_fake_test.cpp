#include <doctest/doctest.h>
#include <poll.h>

#include "bridge/gpio/fake_gpio.hpp"

using namespace hilgate::gpio;
using namespace std::chrono_literals;

namespace {

bool readable(int fd) {
    pollfd p{fd, POLLIN, 0};
    return ::poll(&p, 1, 0) == 1 && (p.revents & POLLIN);  // zero timeout: a state check, not a wait
}

FakeGpioBackend bench() {
    FakeGpioBackend fake;
    fake.add_chip("gpiochip0", "pinctrl-test", {"WOW", "", "RELAY", "LAMP"});
    fake.add_chip("gpiochip1", "expander", {"A0", "A1"});
    return fake;
}

}  // namespace

TEST_CASE("fake gpio: chips by name, number, path and label; lines by name or offset") {
    auto fake = bench();
    REQUIRE(fake.list_chips()->size() == 2);
    CHECK((*fake.open_chip("gpiochip1"))->info().label == "expander");
    CHECK((*fake.open_chip("1"))->info().name == "gpiochip1");
    CHECK((*fake.open_chip("/dev/gpiochip0"))->info().name == "gpiochip0");
    auto chip = fake.open_chip("pinctrl-test");
    REQUIRE(chip);
    CHECK(*(*chip)->find_line("RELAY") == 2u);
    CHECK(*(*chip)->find_line("1") == 1u);
    CHECK((*chip)->find_line("NOPE").error().code == GpioErrc::line_not_found);
    CHECK((*chip)->find_line("9").error().code == GpioErrc::line_not_found);
    CHECK(fake.open_chip("gpiochip7").error().code == GpioErrc::chip_not_found);
    CHECK(FakeGpioBackend{}.list_chips().error().code == GpioErrc::no_chips);
}

TEST_CASE("fake gpio: active-low inputs report logical edges; only requested edges queue") {
    auto fake = bench();
    auto chip = *fake.open_chip("gpiochip0");
    auto wow = *chip->request_input(0, InputSettings{Edge::rising, Bias::pull_up, true}, "test");
    CHECK(*wow->get_value() == 0);  // pulled up, active-low: electrically high is inactive
    CHECK_FALSE(readable(wow->event_fd()));
    fake.drive("gpiochip0", 0, 0, 5ms);  // electrically low: a logical rising edge
    CHECK(readable(wow->event_fd()));
    fake.drive("gpiochip0", 0, 1, 6ms);  // logical falling: not requested
    std::array<EdgeEvent, 4> events{};
    REQUIRE(*wow->read_events(events) == 1);
    CHECK(events[0].edge == Edge::rising);
    CHECK(events[0].timestamp == 5ms);
    CHECK_FALSE(readable(wow->event_fd()));
    CHECK(*wow->read_events(events) == 0);
}

TEST_CASE("fake gpio: a line has one owner; releasing frees it; a foreign consumer blocks it") {
    auto fake = bench();
    auto chip = *fake.open_chip("gpiochip0");
    {
        auto relay = chip->request_output(2, OutputSettings{1, false}, "hilgate");
        REQUIRE(relay);
        CHECK(chip->line_info(2)->consumer == "hilgate");
        CHECK(chip->request_input(2, InputSettings{}, "other").error().code == GpioErrc::line_busy);
    }
    CHECK(chip->line_info(2)->used == false);
    CHECK(chip->request_input(2, InputSettings{}, "other"));
    fake.hold_by_other("gpiochip0", 3, "gpio-leds");
    CHECK(chip->request_output(3, OutputSettings{}, "hilgate").error().code == GpioErrc::line_busy);
}

TEST_CASE("fake gpio: outputs record electrical levels, inverted when active-low") {
    auto fake = bench();
    auto chip = *fake.open_chip("gpiochip0");
    auto lamp = *chip->request_output(3, OutputSettings{0, true}, "hilgate");
    REQUIRE(lamp->set_value(1));
    REQUIRE(lamp->set_value(0));
    CHECK(fake.line("gpiochip0", 3).written == std::vector<int>{1, 0, 1});
    auto wow = *chip->request_input(0, InputSettings{Edge::none}, "t");
    CHECK(wow->event_fd() == -1);
    CHECK_FALSE(wow->set_value(1));
}

TEST_CASE("fake gpio: the event queue holds 16 edges like the kernel's, then drops and counts") {
    auto fake = bench();
    auto chip = *fake.open_chip("gpiochip0");
    auto wow = *chip->request_input(0, InputSettings{Edge::both}, "t");
    for (int i = 1; i <= 20; ++i) fake.drive("gpiochip0", 0, i % 2, std::chrono::milliseconds(i));
    CHECK(fake.line("gpiochip0", 0).dropped == 4);
    std::array<EdgeEvent, 32> events{};
    CHECK(*wow->read_events(events) == FakeGpioBackend::kQueueDepth);
}
