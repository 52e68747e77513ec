#include <doctest/doctest.h>

#include "bridge/gpio/line_spec.hpp"

using namespace hilgate::gpio;
using namespace std::chrono_literals;

TEST_CASE("line spec: CHIP:LINE splits at the last colon") {
    auto ref = parse_line_ref("gpiochip0:17");
    REQUIRE(ref);
    CHECK(ref->chip == "gpiochip0");
    CHECK(ref->line == "17");
    ref = parse_line_ref("pinctrl-bcm2711:WOW");
    REQUIRE(ref);
    CHECK(ref->chip == "pinctrl-bcm2711");
    CHECK(ref->line == "WOW");
    CHECK_FALSE(parse_line_ref("gpiochip0"));
    CHECK_FALSE(parse_line_ref(":17"));
    CHECK_FALSE(parse_line_ref("gpiochip0:"));
}

TEST_CASE("line spec: assignments and values") {
    auto a = parse_assignment("RELAY=off");
    REQUIRE(a);
    CHECK(a->line == "RELAY");
    CHECK(a->value == 0);
    CHECK(parse_assignment("17=1")->value == 1);
    CHECK(parse_assignment("lamp=active")->value == 1);
    CHECK_FALSE(parse_assignment("17"));
    CHECK_FALSE(parse_assignment("=1"));
    const auto bad = parse_assignment("17=2");
    REQUIRE_FALSE(bad);
    CHECK(bad.error().find("'2'") != std::string::npos);
}

TEST_CASE("line spec: edge, bias and drive names") {
    CHECK(*parse_edge("rising") == Edge::rising);
    CHECK(*parse_edge("both") == Edge::both);
    CHECK(*parse_bias("pull-up") == Bias::pull_up);
    CHECK(*parse_bias("disable") == Bias::disable);
    CHECK(*parse_drive("open-drain") == Drive::open_drain);
    CHECK_FALSE(parse_edge("up"));
    CHECK_FALSE(parse_bias("pullup"));
    CHECK(parse_bias("pullup").error().find("pull-up") != std::string::npos);  // lists the choices
}

TEST_CASE("line spec: durations with units; a bare number takes the default unit") {
    CHECK(*parse_duration("5ms") == 5ms);
    CHECK(*parse_duration("0.25s") == 250ms);
    CHECK(*parse_duration("200us") == 200us);
    CHECK(*parse_duration("7") == 7ms);
    CHECK(*parse_duration("1.5", 1s) == 1500ms);
    CHECK(*parse_duration("0") == 0ns);
    CHECK_FALSE(parse_duration("-1ms"));
    CHECK_FALSE(parse_duration("5 ms"));
    CHECK_FALSE(parse_duration("fast"));
    CHECK_FALSE(parse_duration(""));
}
