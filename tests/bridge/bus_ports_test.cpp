// The bridge's CAN and Modbus-client bus ports against real peers: a second node on the in-process CAN
// loopback (what the bridge uses where the kernel has no CAN) and libmodbus over TCP on loopback.
#include <doctest/doctest.h>
#include <chrono>
#include <thread>

#include <sys/epoll.h>
#include <cmath>
#include <cstring>

#include "bridge/config/config_error.hpp"
#include "bridge/engine/can_port.hpp"
#include "bridge/engine/gpio_port.hpp"
#include "bridge/engine/modbus_client_port.hpp"
#include "bridge/gpio/fake_gpio.hpp"
#include "drivers/can/loopback.hpp"
#include "tests/bridge/port_fixture.hpp"

using namespace hilgate;
using namespace hilgate::engine;
using namespace hilgate::engine::test;

namespace {

config::BusConfig can_bus(const std::string& interface) {
    config::BusConfig b;
    b.name = "can-test";
    b.kind = config::BusKind::can;
    b.extra.insert("interface", interface);
    b.extra.insert("fallback", "loopback");
    b.file = "test.toml";
    b.line = 1;
    return b;
}

config::Binding binding(toml::table spec) {
    config::Binding b;
    b.bus = "can-test";
    b.spec = std::move(spec);
    b.file = "test.toml";
    b.line = 7;
    return b;
}

// A CANaerospace frame written out by hand: id, node, type, service, message code, big-endian data.

config::BusConfig gpio_bus(std::string_view table) {
    config::BusConfig bus;
    bus.name = "discretes";
    bus.kind = config::BusKind::gpio;
    bus.extra = toml::parse(table);
    return bus;
}

}  // namespace

TEST_CASE("can port: CANaerospace frames from another node become measurements, status types map to flags") {
    // An interface name no machine has: the port falls back to the in-process loopback, peers join it by
    // name.
    const auto bus = can_bus("hg-test-can-in");
    CanPort port(bus, 0, true);
    config::ParameterConfig p;
    p.name = "pitch";
    CHECK(port.bind_input(3, p, binding(toml::table{{"name", "body_pitch_angle"}, {"max_interval_ms", 60}}))
              .max_s == doctest::Approx(0.06));
    port.start();
    REQUIRE(port.on_loopback());
    auto peer = can::LoopbackBus::open("hilgate:hg-test-can-in");
    REQUIRE(peer);
    EventLoop loop;
    RecordingHost host;
    host.want_frames = true;
    port.attach(loop, host);

    // 2.5 deg as a big-endian IEEE float is 40 20 00 00; id 311 = body pitch angle.
    REQUIRE((*peer)->send(canas_frame(311, 9, 2, 0, {0x40, 0x20, 0x00, 0x00})));
    REQUIRE((*peer)->send(canas_frame(311, 9, 0, 1, {})));                        // NODATA: no computed data
    REQUIRE((*peer)->send(canas_frame(311, 9, 1, 3, {0x00, 0x00, 0x00, 0x07})));  // ERROR, and code 2 lost
    REQUIRE((*peer)->send(canas_frame(312, 9, 2, 0, {0x3F, 0x80, 0x00, 0x00})));  // not bound: filtered out
    REQUIRE((*peer)->send(canas_frame(311, 9, 6, 4, {0xFF, 0xFE})));  // SHORT -2 where FLOAT is bound
    run_until(loop, [&] { return host.measurements.size() >= 4; });

    REQUIRE(host.measurements.size() == 4);
    CHECK(host.parameters[0] == 3);
    CHECK(host.measurements[0].value == doctest::Approx(2.5));
    CHECK(host.measurements[0].status_valid);
    // the capture time is the loopback's send time, a little before now
    CHECK(host.measurements[0].t_s <= 5.0);
    CHECK(host.measurements[0].t_s > 4.9);
    CHECK_FALSE(host.measurements[1].status_valid);
    CHECK_FALSE(host.measurements[1].failure_declared);
    CHECK_FALSE(host.measurements[2].status_valid);
    CHECK(host.measurements[2].failure_declared);
    // decoded by the frame's own type, one count its resolution, and the mismatch counted
    CHECK(host.measurements[3].value == doctest::Approx(-2.0));
    CHECK(host.measurements[3].quantum == doctest::Approx(1.0));
    CHECK(host.measurements[0].quantum == 0.0);
    CHECK(port.counters().type_mismatches == 1);
    CHECK(port.counters().decode_errors == 0);
    CHECK(port.counters().frames_in == 4);
    CHECK(port.counters().lost == 1);
    REQUIRE(host.frames.size() == 4);
    CHECK(host.frames[0].kind == FrameKind::can_frame);
    CHECK(host.frames[0].id == 311);
    CHECK(host.frames[0].len == 8);
    CHECK(host.frames[0].data[4] == 0x40);
}

TEST_CASE(
    "can port: decisions go out as CANaerospace with the bridge's node id; NCD as NODATA, failure as ERROR") {
    auto bus = can_bus("hg-test-can-out");
    bus.extra.insert("node_id", 42);
    CanPort port(bus, 0, true);
    config::ParameterConfig p;
    p.name = "heading";
    port.bind_output(0, p, binding(toml::table{{"id", 321}}));
    port.start();
    auto sut = can::LoopbackBus::open("hilgate:hg-test-can-out");
    REQUIRE(sut);
    EventLoop loop;
    RecordingHost host;
    host.want_frames = true;
    port.attach(loop, host);

    port.publish(0, Decision{-1.5, PublishStatus::normal, false}, validate::Health::ok);
    port.publish(0, Decision{0.0, PublishStatus::ncd, true}, validate::Health::failed);
    port.publish(0, Decision{0.0, PublishStatus::failure_warning, true}, validate::Health::failed);
    can::CanFrame f;
    REQUIRE((*sut)->receive(f).value());
    CHECK(f.id == 321);  // heading angle
    CHECK(f.len == 8);
    // node 42, FLOAT, service 0, message code 0, then -1.5f = BF C0 00 00
    const std::uint8_t normal[8] = {42, 2, 0, 0, 0xBF, 0xC0, 0x00, 0x00};
    CHECK(std::memcmp(f.data.data(), normal, 8) == 0);
    REQUIRE((*sut)->receive(f).value());
    CHECK(f.len == 4);
    CHECK(f.data[1] == 0);  // NODATA
    CHECK(f.data[3] == 1);  // the message code rolls on
    REQUIRE((*sut)->receive(f).value());
    CHECK(f.data[1] == 1);  // ERROR
    CHECK(port.counters().frames_out == 3);
}

TEST_CASE("can port: binding errors name the binding's line") {
    const auto bus = can_bus("hg-test-can-cfg");
    CanPort port(bus, 0, false);
    config::ParameterConfig p;
    CHECK_THROWS_AS(port.bind_input(0, p, binding(toml::table{{"id", 4000}})), config::ConfigError);
    CHECK_THROWS_AS(port.bind_input(0, p, binding(toml::table{{"name", "no_such_parameter"}})),
                    config::ConfigError);
    CHECK_THROWS_AS(port.bind_input(0, p, binding(toml::table{{"id", 311}, {"type", "ACHAR"}})),
                    config::ConfigError);
    CHECK_THROWS_AS(port.bind_output(0, p, binding(toml::table{{"id", 311}, {"max_interval_ms", 5}})),
                    config::ConfigError);
    try {
        port.bind_input(0, p, binding(toml::table{{"type", "FLOAT"}}));
        FAIL("no error");
    } catch (const config::ConfigError& e) {
        CHECK(std::string(e.what()).starts_with("test.toml:7: "));
        CHECK(std::string(e.what()).find("needs id") != std::string::npos);
    }
}

TEST_CASE("modbus client port: polls its (emulated) device over TCP and delivers SI values") {
    config::BusConfig bus;
    bus.name = "test-set";
    bus.kind = config::BusKind::modbus_client;
    bus.emulate = true;
    bus.extra.insert("host", "127.0.0.1");
    bus.extra.insert("port", free_tcp_port());
    bus.extra.insert("period_ms", 10);
    ModbusClientPort port(bus, 0, true);
    config::ParameterConfig p;
    p.name = "altitude";
    config::Binding b;
    b.bus = "test-set";
    b.spec = toml::table{{"address", 4}, {"type", "f32"}, {"order", "CDAB"}, {"unit", "ft"}};
    const Intervals intervals = port.bind_input(1, p, b);
    CHECK(intervals.wall_clock);
    CHECK(intervals.max_s == doctest::Approx(0.03));
    port.start();
    EventLoop loop;
    RecordingHost host;
    host.want_frames = true;
    port.attach(loop, host);
    port.emulate(1, 0.0, 304.8, {});  // 1000 ft into the device's registers
    run_until(loop, [&] { return !host.measurements.empty(); });
    REQUIRE_FALSE(host.measurements.empty());
    CHECK(host.parameters[0] == 1);
    CHECK(host.measurements[0].value == doctest::Approx(304.8));
    CHECK(host.measurements[0].t_s <= 5.0);
    CHECK(port.counters().values_in >= 1);
    CHECK(port.device_counters().ok >= 1);
    // At the end of a run the poller stops: the counters the final table shows are the last ones.
    port.stop();
    const auto polls = port.device_counters().polls;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // 10 periods
    CHECK(port.device_counters().polls == polls);
}

TEST_CASE(
    "gpio port: an input is a 0/1 source and its trigger an event; an output follows a fault's target") {
    gpio::FakeGpioBackend fake;
    fake.add_chip("gpiochip0", "test", {"WOW", "RELAY"});
    const auto bus = gpio_bus(R"(
        [[input]]
        parameter = "wow"
        line = "gpiochip0:WOW"
        triggers = { touchdown = "rising" }
        [[output]]
        name = "adc_power"
        line = "gpiochip0:RELAY"
        rest = 1
        follow_faults = ["baro.altitude_m"]
    )");
    GpioPort port(bus, 0, true, &fake);
    config::ParameterConfig p;
    config::Binding b;
    b.bus = "discretes";
    b.spec = toml::table{{"input", "wow"}};
    port.bind_input(2, p, b);
    b.spec = toml::table{{"input", "nose_gear"}};
    CHECK_THROWS_AS(port.bind_input(3, p, b), config::ConfigError);
    port.start();
    EventLoop loop;
    RecordingHost host;
    host.want_frames = true;
    port.attach(loop, host);
    REQUIRE(host.measurements.size() == 1);  // the level at start
    CHECK(host.parameters[0] == 2);
    CHECK(host.measurements[0].value == 0);

    gpio::MonotonicClock clock;
    fake.drive("gpiochip0", 0, 1, clock.now());  // weight on wheels
    run_until(loop, [&] { return host.measurements.size() >= 2; });
    REQUIRE(host.measurements.size() == 2);
    CHECK(host.measurements[1].value == 1);
    REQUIRE(host.events.size() == 1);
    CHECK(host.events[0] == "touchdown");

    CHECK(fake.line("gpiochip0", 1).physical == 1);  // at rest
    port.on_fault("drift baro.altitude_m", "baro.altitude_m", true);
    CHECK(fake.line("gpiochip0", 1).physical == 0);  // the relay cuts the sensor while its fault is active
    port.on_fault("drift baro.altitude_m", "baro.altitude_m", false);
    CHECK(fake.line("gpiochip0", 1).physical == 1);
}

TEST_CASE("gpio port: a debounced edge is delivered when its window ends, by the deadline timer alone") {
    gpio::FakeGpioBackend fake;
    fake.add_chip("gpiochip0", "test", {"WOW"});
    GpioPort port(gpio_bus(R"(
        [[input]]
        parameter = "wow"
        line = "gpiochip0:WOW"
        debounce = "20ms"
    )"),
                  0, true, &fake);
    config::ParameterConfig p;
    port.bind_input(0, p, binding(toml::table{{"input", "wow"}}));
    port.start();
    EventLoop loop;
    RecordingHost host;
    host.want_frames = true;
    port.attach(loop, host);
    loop.after_dispatch([&] { port.flush(); });  // as the engine does: re-arms the timer at the next deadline
    REQUIRE(host.measurements.size() == 1);
    gpio::MonotonicClock clock;
    fake.drive("gpiochip0", 0, 1, clock.now());
    // The edge opens a 20 ms window; nothing else reads the line, so only the timer can end it.
    run_until(loop, [&] { return host.measurements.size() >= 2; });
    REQUIRE(host.measurements.size() == 2);
    CHECK(host.measurements[1].value == 1);
}
