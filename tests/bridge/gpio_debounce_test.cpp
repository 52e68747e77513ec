#include <doctest/doctest.h>

#include "bridge/gpio/debounce.hpp"

using namespace hilgate::gpio;
using namespace std::chrono_literals;

TEST_CASE("debounce: a level is accepted once it held the whole window, stamped with its edge") {
    Debouncer d(5ms, 0, 0ns);
    CHECK_FALSE(d.on_raw(1, 10ms));
    REQUIRE(d.deadline());
    CHECK(*d.deadline() == 15ms);
    CHECK_FALSE(d.on_time(15ms - 1ns));
    CHECK(d.level() == 0);
    const auto change = d.on_time(15ms);
    REQUIRE(change);
    CHECK(change->level == 1);
    CHECK(change->previous == 0);
    CHECK(change->t == 10ms);  // the edge, not the window's end
    CHECK(d.level() == 1);
    CHECK_FALSE(d.deadline());
}

TEST_CASE("debounce: contact bounce restarts the window; the last edge stamps the level") {
    Debouncer d(5ms, 0, 0ns);
    d.on_raw(1, 10ms);
    d.on_raw(0, 11ms);  // back to the stable level: a rejected bounce
    d.on_raw(1, 12ms);
    d.on_raw(0, 12500us);  // second bounce
    d.on_raw(1, 13ms);
    CHECK(d.rejected() == 2);
    CHECK(*d.deadline() == 18ms);
    CHECK_FALSE(d.on_time(17ms));
    const auto change = d.on_time(18ms);
    REQUIRE(change);
    CHECK(change->t == 13ms);
}

TEST_CASE("debounce: a glitch shorter than the window never changes the level") {
    Debouncer d(5ms, 1, 0ns);
    CHECK_FALSE(d.on_raw(0, 100ms));
    CHECK_FALSE(d.on_raw(1, 104ms));
    CHECK_FALSE(d.deadline());
    CHECK_FALSE(d.on_time(1s));
    CHECK(d.level() == 1);
    CHECK(d.rejected() == 1);
}

TEST_CASE("debounce: an edge exactly one window long is accepted") {
    Debouncer d(5ms, 0, 0ns);
    d.on_raw(1, 10ms);
    const auto change = d.on_raw(0, 15ms);  // the loop never ran on_time, the next edge closes the window
    REQUIRE(change);
    CHECK(change->level == 1);
    CHECK(change->t == 10ms);
    CHECK(*d.deadline() == 20ms);  // and the falling edge now waits its own window
    const auto back = d.on_time(20ms);
    REQUIRE(back);
    CHECK(back->level == 0);
    CHECK(back->previous == 1);
    CHECK(back->t == 15ms);
}

TEST_CASE("debounce: a zero window passes edges straight through and ignores repeats") {
    Debouncer d(0ns, 0, 0ns);
    const auto up = d.on_raw(1, 1ms);
    REQUIRE(up);
    CHECK(up->t == 1ms);
    CHECK_FALSE(d.on_raw(1, 2ms));
    CHECK_FALSE(d.deadline());
    const auto down = d.on_raw(0, 3ms);
    REQUIRE(down);
    CHECK(down->level == 0);
}
