#include <doctest/doctest.h>

#include "bridge/gpio/pulse_train.hpp"

using namespace hilgate::gpio;
using namespace std::chrono_literals;

TEST_CASE("pulse train: edges come from the origin, so 3 Hz lands on whole seconds forever") {
    const Timestamp origin = 100s;
    auto train = PulseTrain::make(3.0, 10ms, origin);
    REQUIRE(train);
    CHECK(train->rising_edge(0) == origin);
    CHECK(train->rising_edge(1) == origin + 333'333'333ns);  // floor(1e9 / 3)
    CHECK(train->rising_edge(2) == origin + 666'666'666ns);
    CHECK(train->rising_edge(3) == origin + 1s);  // a rounded period added 3 times gives 999'999'999
    CHECK(train->rising_edge(3000) == origin + 1000s);
    CHECK(train->rising_edge(3LL * 86400 * 365) == origin + 86400s * 365);  // a year at 3 Hz: still exact
    CHECK(train->falling_edge(3) == origin + 1s + 10ms);
}

TEST_CASE("pulse train: level at the edges") {
    auto train = PulseTrain::make(3.0, 10ms, 0ns);
    REQUIRE(train);
    CHECK(train->level_at(-1ns) == 0);
    CHECK(train->level_at(0ns) == 1);
    CHECK(train->level_at(10ms - 1ns) == 1);
    CHECK(train->level_at(10ms) == 0);
    CHECK(train->level_at(333'333'332ns) == 0);
    CHECK(train->level_at(333'333'333ns) == 1);
    CHECK(train->level_at(1s) == 1);
    CHECK(train->level_at(1s - 1ns) == 0);
}

TEST_CASE("pulse train: driven on time it alternates rising/falling deadlines") {
    auto train = PulseTrain::make(10.0, 20ms, 0ns);
    REQUIRE(train);
    CHECK(train->next_deadline() == 0ns);
    CHECK(train->on_time(0ns) == 1);
    CHECK(train->next_deadline() == 20ms);
    CHECK(train->on_time(20ms) == 0);
    CHECK(train->next_deadline() == 100ms);
    CHECK(train->on_time(100ms) == 1);
    CHECK(train->on_time(120ms) == 0);
    CHECK(train->pulses() == 2);
    CHECK(train->missed() == 0);
    CHECK(train->max_lateness() == 0ns);
}

TEST_CASE("pulse train: a late loop shortens one pulse, skips whole ones and keeps the schedule") {
    auto train = PulseTrain::make(10.0, 20ms, 0ns);
    REQUIRE(train);
    train->on_time(0ns);
    train->on_time(20ms);
    // Stalled until 310 ms: pulses 1 (100 ms) and 2 (200 ms) were never driven; pulse 3 is still high.
    CHECK(train->on_time(310ms) == 1);
    CHECK(train->missed() == 2);
    CHECK(train->pulses() == 2);
    CHECK(train->next_deadline() == 320ms);  // falls on schedule, not 20 ms after we raised it
    // Stalled until 450 ms: pulse 4 (400..420 ms) came and went.
    CHECK(train->on_time(450ms) == 0);
    CHECK(train->missed() == 3);
    CHECK(train->next_deadline() == 500ms);
    CHECK(train->max_lateness() == 210ms);  // 310 ms against the 100 ms deadline
}

TEST_CASE("pulse train: resync skips pulses without calling them missed") {
    auto train = PulseTrain::make(1.0, 100ms, 0ns);
    REQUIRE(train);
    train->on_time(0ns);
    train->on_time(100ms);
    train->resync(3500ms);
    CHECK(train->next_deadline() == 4s);
    CHECK(train->on_time(4s) == 1);
    CHECK(train->missed() == 0);
    CHECK(train->pulses() == 2);
}

TEST_CASE("pulse train: impossible settings are refused") {
    CHECK_FALSE(PulseTrain::make(0.0, 1ms, 0ns));
    CHECK_FALSE(PulseTrain::make(-5.0, 1ms, 0ns));
    CHECK_FALSE(PulseTrain::make(10.0, 100ms, 0ns));  // width = period: the line would never fall
    CHECK_FALSE(PulseTrain::make(10.0, 0ns, 0ns));
    CHECK_FALSE(PulseTrain::make(2e6, 100ns, 0ns));
    CHECK(PulseTrain::make(10.0, 99ms, 0ns));
}
