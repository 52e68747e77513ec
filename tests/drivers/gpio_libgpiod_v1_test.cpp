// The libgpiod v1 backend without hardware: what it says when there is no chip, or a file that is not one.
// (This kernel has no gpiochip, gpio-sim or gpio-mockup; line requests are covered through the fake.)
#include <doctest/doctest.h>
#include <gpiod.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "drivers/gpiod/libgpiod_v1.hpp"

using namespace hilgate::gpio;

namespace {

struct TempDir {
    std::string path;
    TempDir() {
        char pattern[] = "/tmp/hilgate-gpio-XXXXXX";
        path = ::mkdtemp(pattern);
    }
    ~TempDir() { std::filesystem::remove_all(path); }
};

}  // namespace

TEST_CASE("libgpiod v1: the library is the 1.x API this backend is written for") {
    CHECK(std::string(libgpiod_version()).starts_with("1."));
}

TEST_CASE("libgpiod v1: no gpiochip at all is its own error, and says where it looked") {
    TempDir dir;
    auto backend = make_libgpiod_v1_backend(dir.path);
    const auto chips = backend->list_chips();
    REQUIRE_FALSE(chips);
    CHECK(chips.error().code == GpioErrc::no_chips);
    CHECK(chips.error().message.starts_with("no GPIO chips found (" + dir.path + "/gpiochip*)"));
    const auto chip = backend->open_chip("gpiochip0");
    REQUIRE_FALSE(chip);
    CHECK(chip.error().code == GpioErrc::no_chips);
}

TEST_CASE("libgpiod v1: a gpiochip name that is not a GPIO character device") {
    TempDir dir;
    std::ofstream(dir.path + "/gpiochip0") << "not a device";
    std::ofstream(dir.path + "/gpiochipX") << "ignored: not gpiochip<number>";
    auto backend = make_libgpiod_v1_backend(dir.path);
    const auto chips = backend->list_chips();
    REQUIRE_FALSE(chips);
    CHECK(chips.error().code == GpioErrc::not_a_chip);
    CHECK(chips.error().message.find(dir.path + "/gpiochip0") != std::string::npos);
    CHECK(backend->open_chip("0").error().code == GpioErrc::not_a_chip);
    CHECK(backend->open_chip("/dev/null").error().code == GpioErrc::not_a_chip);
    CHECK(backend->open_chip(dir.path + "/missing").error().code == GpioErrc::chip_not_found);
    const auto by_label = backend->open_chip("pinctrl-bcm2711");  // a label: every chip must be opened
    REQUIRE_FALSE(by_label);
    CHECK(by_label.error().code == GpioErrc::not_a_chip);
}

TEST_CASE("libgpiod v1: an unknown chip name is tried as a label; an unopenable chip is the reported cause") {
    TempDir dir;
    std::ofstream(dir.path + "/gpiochip0") << "";
    std::ofstream(dir.path + "/gpiochip4") << "";
    auto backend = make_libgpiod_v1_backend(dir.path);
    const auto chip = backend->open_chip("gpiochip9");
    REQUIRE_FALSE(chip);
    // gpiochip9 matches no entry, so it is tried as a label; the chips cannot be opened, which is the news.
    CHECK(chip.error().code == GpioErrc::not_a_chip);
}

TEST_CASE("libgpiod v1: request flags map to the GPIOD_LINE_REQUEST_FLAG bits of gpiod.h") {
    CHECK(v1_request_flags(false, Bias::as_is, Drive::push_pull) == 0);
    CHECK(v1_request_flags(true, Bias::as_is, Drive::push_pull) == GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW);
    CHECK(v1_request_flags(true, Bias::pull_up, Drive::push_pull) ==
          (GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW | GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP));
    CHECK(v1_request_flags(false, Bias::pull_down, Drive::open_drain) ==
          (GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN | GPIOD_LINE_REQUEST_FLAG_OPEN_DRAIN));
    CHECK(v1_request_flags(false, Bias::disable, Drive::open_source) ==
          (GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE | GPIOD_LINE_REQUEST_FLAG_OPEN_SOURCE));
    // The literal bit positions of libgpiod 1.6, so a header change cannot pass silently.
    CHECK(v1_request_flags(true, Bias::pull_up, Drive::open_drain) == ((1 << 2) | (1 << 5) | (1 << 0)));
}
