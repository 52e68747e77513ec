// CAN bindings to DBC signals: frames written byte by byte from the DBC below (not by our encoder) decoded
// through the CanPort on the in-process loopback to SI values; decisions encoded into the same messages and
// checked against hand-computed bytes; configuration errors at their line; replay's treatment of DBC samples
// and of CANaerospace ERROR frames.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bridge/config/config_error.hpp"
#include "bridge/engine/can_port.hpp"
#include "bridge/replay/recorded_stream.hpp"
#include "drivers/can/loopback.hpp"
#include "tests/bridge/port_fixture.hpp"
#include "tests/bridge/record_fixture.hpp"

using namespace hilgate;
using namespace hilgate::engine;
using namespace hilgate::engine::test;
using record::test::TempDir;

namespace {

constexpr double kFt = 0.3048;  // m, exactly
constexpr double kKt = 1852.0 / 3600.0;

// AIR_DATA (0x123): BaroAlt intel unsigned 16 bits at 0, 0.5 ft - 1000; VertSpeed intel signed 16 at 16,
// ft/min; Cas motorola unsigned 12 bits, MSB at bit 39 (byte 4 bit 7 .. byte 5 bit 4), 0.1 kt; Temp motorola
// signed 12, MSB at bit 43 (byte 5 bit 3 .. byte 6 bit 0), 0.25 degC. NAV_MUX (29-bit 0x18FEF100): Page
// multiplexor at 0, Heading (page 1) and Track (page 2) share bits 8..23 at 0.01 deg, GroundSpeed at 24..39
// in every page.
constexpr const char* kDbc = R"(VERSION ""

BU_: ADC NAV

BO_ 291 AIR_DATA: 8 ADC
 SG_ BaroAlt : 0|16@1+ (0.5,-1000) [-1000|31767.5] "ft" NAV
 SG_ VertSpeed : 16|16@1- (1,0) [-32768|32767] "ft/min" NAV
 SG_ Cas : 39|12@0+ (0.1,0) [0|409.5] "kt" NAV
 SG_ Temp : 43|12@0- (0.25,0) [-512|511.75] "degC" NAV

BO_ 2566844672 NAV_MUX: 8 NAV
 SG_ Page M : 0|8@1+ (1,0) [0|255] "" ADC
 SG_ Heading m1 : 8|16@1+ (0.01,0) [0|360] "deg" ADC
 SG_ Track m2 : 8|16@1+ (0.01,0) [0|360] "deg" ADC
 SG_ GroundSpeed : 24|16@1+ (0.01,0) [0|655.35] "m/s" ADC

BO_ 512 ODD_UNITS: 2 ADC
 SG_ Depth : 0|16@1+ (1,0) [0|65535] "fathom" NAV
)";

config::BusConfig dbc_bus(const std::string& interface, const std::string& dbc_path) {
    config::BusConfig b;
    b.name = "nav";
    b.kind = config::BusKind::can;
    b.extra.insert("interface", interface);
    b.extra.insert("fallback", "loopback");
    b.extra.insert("dbc", dbc_path);  // absolute: a hand-made table has no file to be relative to
    b.file = "test.toml";
    b.line = 1;
    return b;
}

config::Binding signal(const std::string& message, const std::string& name) {
    config::Binding b;
    b.bus = "nav";
    b.spec = toml::table{{"message", message}, {"signal", name}};
    b.file = "test.toml";
    b.line = 9;
    return b;
}

can::CanFrame frame(std::uint32_t id, bool extended, std::initializer_list<std::uint8_t> data) {
    can::CanFrame f;
    f.id = id;
    f.extended = extended;
    f.len = static_cast<std::uint8_t>(data.size());
    std::size_t i = 0;
    for (auto d : data) f.data[i++] = d;
    return f;
}

std::string error_of(auto&& f) {
    try {
        f();
    } catch (const config::ConfigError& e) {
        return e.what();
    }
    return "no error";
}

}  // namespace

TEST_CASE("can dbc: frames of bound messages decode to SI values, multiplexed signals only on their page") {
    TempDir dir;
    const auto bus = dbc_bus("hg-test-dbc-in", dir.write("sensors.dbc", kDbc));
    CanPort port(bus, 0, true);
    const config::ParameterConfig p;
    const char* air[] = {"BaroAlt", "VertSpeed", "Cas", "Temp"};
    for (std::size_t i = 0; i < 4; ++i) port.bind_input(i, p, signal("AIR_DATA", air[i]));
    port.bind_input(4, p, signal("NAV_MUX", "Heading"));
    port.bind_input(5, p, signal("NAV_MUX", "GroundSpeed"));
    port.start();
    REQUIRE(port.on_loopback());
    auto peer = can::LoopbackBus::open("hilgate:hg-test-dbc-in");
    REQUIRE(peer);
    EventLoop loop;
    RecordingHost host;
    port.attach(loop, host);

    // 5000 ft: (5000 + 1000) / 0.5 = 12000 = 0x2EE0; -500 ft/min = 0xFE0C; 250.0 kt = 2500 = 0x9C4 (byte 4
    // 0x9C, byte 5 high nibble 4); -12.5 degC = -50 = 0xFCE in 12 bits (byte 5 low nibble F, byte 6 0xCE)
    REQUIRE((*peer)->send(frame(0x123, false, {0xE0, 0x2E, 0x0C, 0xFE, 0x9C, 0x4F, 0xCE, 0x00})));
    // page 1: heading 123.45 deg = 12345 = 0x3039; ground speed 55.50 m/s = 5550 = 0x15AE
    REQUIRE((*peer)->send(frame(0x18FEF100, true, {0x01, 0x39, 0x30, 0xAE, 0x15, 0, 0, 0})));
    // page 2 carries Track (unbound) where Heading was: only the ground speed
    REQUIRE((*peer)->send(frame(0x18FEF100, true, {0x02, 0x78, 0x69, 0xAE, 0x15, 0, 0, 0})));
    REQUIRE((*peer)->send(frame(0x18FEF100, true, {0x01, 0x39, 0x30})));  // too short for GroundSpeed
    REQUIRE((*peer)->send(frame(0x123, false, {0xE0, 0x2E, 0x0C, 0xFE, 0x9C, 0x4F})));  // too short for Temp
    REQUIRE((*peer)->send(frame(0x18FEF100, true, {})));                                // no multiplexor
    REQUIRE((*peer)->send(frame(0x200, false, {1, 2})));  // in the DBC, not bound: filtered out
    run_until(loop, [&] { return port.counters().frames_in >= 6; });

    REQUIRE(host.measurements.size() == 7);
    const std::vector<std::size_t> order{0, 1, 2, 3, 4, 5, 5};
    CHECK(host.parameters == order);
    const auto& m = host.measurements;
    CHECK(m[0].value == doctest::Approx(5000 * kFt));
    CHECK(m[1].value == doctest::Approx(-500 * kFt / 60));
    CHECK(m[2].value == doctest::Approx(250 * kKt));
    CHECK(m[3].value == doctest::Approx(260.65));  // K
    CHECK(m[4].value == doctest::Approx(123.45));
    CHECK(m[5].value == doctest::Approx(55.5));
    CHECK(m[6].value == doctest::Approx(55.5));
    // one count of each signal, in SI
    CHECK(m[0].quantum == doctest::Approx(0.5 * kFt));
    CHECK(m[2].quantum == doctest::Approx(0.1 * kKt));
    CHECK(m[3].quantum == doctest::Approx(0.25));
    CHECK(m[1].raw == static_cast<std::uint32_t>(-500));
    for (const auto& x : m) {
        CHECK(x.status_valid);
        CHECK_FALSE(x.failure_declared);
        CHECK(x.t_s <= 5.0);
        CHECK(x.t_s > 4.9);
    }
    CHECK(port.counters().frames_in == 6);
    CHECK(port.counters().decode_errors == 3);
    CHECK(port.counters().unknown_ids == 0);
}

TEST_CASE("can dbc: a decision is encoded into its message; the other signals keep their last value") {
    TempDir dir;
    const auto bus = dbc_bus("hg-test-dbc-out", dir.write("sensors.dbc", kDbc));
    CanPort port(bus, 0, true);
    const config::ParameterConfig p;
    port.bind_output(0, p, signal("AIR_DATA", "BaroAlt"));
    port.bind_output(1, p, signal("AIR_DATA", "Temp"));
    port.bind_output(2, p, signal("NAV_MUX", "Heading"));
    auto by_id = signal("", "Track");
    by_id.spec.insert_or_assign("message", 0x18FEF100);  // a message by its id
    port.bind_output(3, p, by_id);
    port.start();
    auto sut = can::LoopbackBus::open("hilgate:hg-test-dbc-out");
    REQUIRE(sut);

    port.publish(0, Decision{5000 * kFt, PublishStatus::normal, false}, validate::Health::ok);
    port.publish(1, Decision{260.65, PublishStatus::normal, false}, validate::Health::ok);
    port.publish(2, Decision{123.45, PublishStatus::normal, false}, validate::Health::ok);
    port.publish(3, Decision{270.0, PublishStatus::normal, false}, validate::Health::ok);
    port.publish(0, Decision{0.0, PublishStatus::ncd, true}, validate::Health::failed);  // no status in DBC
    port.publish(0, Decision{1e7, PublishStatus::normal, false}, validate::Health::ok);  // 16 bits cannot
    const std::vector<std::vector<std::uint8_t>> expected{
        {0xE0, 0x2E, 0, 0, 0, 0, 0, 0},
        {0xE0, 0x2E, 0, 0, 0, 0x0F, 0xCE, 0},  // Temp -12.5 degC joins the altitude
        {0x01, 0x39, 0x30, 0, 0, 0, 0, 0},     // page 1, heading 12345
        {0x02, 0x78, 0x69, 0, 0, 0, 0, 0},     // page 2, track 27000
    };
    for (const auto& bytes : expected) {
        can::CanFrame f;
        REQUIRE((*sut)->receive(f).value());
        CHECK(f.len == 8);
        CHECK(std::vector<std::uint8_t>(f.data.begin(), f.data.begin() + f.len) == bytes);
    }
    can::CanFrame f;
    CHECK_FALSE((*sut)->receive(f).value());
    CHECK(port.counters().frames_out == 4);
    CHECK(port.counters().withheld == 1);
    CHECK(port.counters().out_of_range == 1);
}

TEST_CASE("can dbc: an emulated bus plays the signals; the frame goes out when its lead signal steps") {
    TempDir dir;
    auto bus = dbc_bus("hg-test-dbc-emu", dir.write("sensors.dbc", kDbc));
    bus.emulate = true;
    CanPort port(bus, 0, true);
    const config::ParameterConfig p;
    port.bind_input(0, p, signal("AIR_DATA", "BaroAlt"));
    port.bind_input(1, p, signal("AIR_DATA", "Cas"));
    port.start();
    EventLoop loop;
    RecordingHost host;
    port.attach(loop, host);
    port.emulate(1, 1.0, 250 * kKt, {});    // written into the frame, not sent
    port.emulate(0, 1.25, 5000 * kFt, {});  // the lead: sends both
    run_until(loop, [&] { return host.measurements.size() >= 2; });
    REQUIRE(host.measurements.size() == 2);
    CHECK(host.measurements[0].value == doctest::Approx(5000 * kFt));
    CHECK(host.measurements[1].value == doctest::Approx(250 * kKt));
    CHECK(host.measurements[1].t_s == 1.25);
    CHECK(port.counters().emulated_out == 1);
}

TEST_CASE("can dbc: configuration errors name the line") {
    TempDir dir;
    dir.write("sensors.dbc", kDbc);
    dir.write("broken.dbc", "BO_ 291 AIR_DATA: 8 ADC\n SG_ BaroAlt : 0|16@1+ (0.5,-1000) [0|1] ft NAV\n");
    const auto config_with = [&](const std::string& bus_keys, const std::string& source) {
        const std::string text = "[[bus]]\nname = \"nav\"\nkind = \"can\"\ninterface = \"hg-none\"\n" +
                                 bus_keys +
                                 "\n[[sensor]]\nname = \"baro\"\ntype = \"baro_altimeter\"\n"
                                 "\n[[parameter]]\nname = \"alt\"\nmodel = \"baro.altitude_m\"\nsource = " +
                                 source + "\n";
        return config::load_bridge_config(dir.write("bench.toml", text));
    };
    const auto bind = [&](const std::string& bus_keys, const std::string& source) {
        return error_of([&] {
            const auto c = config_with(bus_keys, source);
            CanPort port(c.buses[0], 0, false);
            port.bind_input(0, c.parameters[0], *c.parameters[0].source);
        });
    };
    const std::string bench = dir.path + "/bench.toml";
    const std::string dbc = "dbc = \"sensors.dbc\"";  // relative to the configuration file
    CHECK(bind(dbc, R"({ bus = "nav", message = "AIR_DATA", signal = "BaroAlt" })") == "no error");
    CHECK(bind(dbc, R"({ bus = "nav", message = "NOPE", signal = "BaroAlt" })") ==
          bench + ":13: the DBC has no message 'NOPE'");
    CHECK(bind(dbc, R"({ bus = "nav", message = 291, signal = "Altitude" })") ==
          bench + ":13: message 'AIR_DATA' has no signal 'Altitude'");
    CHECK(bind(dbc, R"({ bus = "nav", message = 4, signal = "Altitude" })") ==
          bench + ":13: the DBC has no message with id 4");
    CHECK(bind(dbc, R"({ bus = "nav", id = 291, message = "AIR_DATA", signal = "BaroAlt" })")
              .starts_with(bench + ":13: a can binding is CANaerospace (id / name, type) or a DBC signal"));
    CHECK(bind(dbc, R"({ bus = "nav", message = "AIR_DATA" })") ==
          bench + ":13: a DBC binding needs both message and signal");
    // an altitude (m) cannot come from a heading (deg), nor from a unit without an SI conversion
    CHECK(bind(dbc, R"({ bus = "nav", message = "NAV_MUX", signal = "Heading" })") ==
          bench + ":13: the bus unit converts to 'deg', parameter 'alt' is in 'm'");
    CHECK(bind(dbc, R"({ bus = "nav", message = "ODD_UNITS", signal = "Depth" })")
              .starts_with(bench + ":13: signal 'Depth': unit 'fathom' has no SI conversion"));
    CHECK(bind(dbc, R"({ bus = "nav", message = "ODD_UNITS", signal = "Depth", unit = "ft" })") ==
          "no error");
    CHECK(bind("", R"({ bus = "nav", message = "AIR_DATA", signal = "BaroAlt" })") ==
          bench + ":13: message and signal need a DBC: dbc = \"file.dbc\" on the bus");
    CHECK(bind("dbc = \"missing.dbc\"", R"({ bus = "nav", id = 320 })") ==
          bench + ":1: dbc '" + dir.path + "/missing.dbc" + "': cannot open DBC file");
    // the DBC's own errors are at its line
    CHECK(bind("dbc = \"broken.dbc\"", R"({ bus = "nav", id = 320 })") ==
          dir.path + "/broken.dbc" + ":2: SG_: expected a quoted unit");
}

TEST_CASE("can dbc: replay gives a DBC sample the live port's resolution and intervals") {
    TempDir dir;
    dir.write("sensors.dbc", kDbc);
    const std::string text = R"([[bus]]
name = "nav"
kind = "can"
interface = "hg-none"
fallback = "loopback"
dbc = "sensors.dbc"

[[parameter]]
name = "alt"
source = { bus = "nav", message = "AIR_DATA", signal = "BaroAlt", min_interval_ms = 20, max_interval_ms = 60 }
)";
    const auto config = config::load_bridge_config(dir.write("bench.toml", text));
    const replay::RecordedStreams streams(config);
    CHECK(streams.encoding(0).min_interval_s == doctest::Approx(0.02));
    CHECK(streams.encoding(0).max_interval_s == doctest::Approx(0.06));
    const auto m = streams.measurement({0, 1.5, 5000 * kFt, 12000, 0, 0});
    CHECK(m.quantum == doctest::Approx(0.5 * kFt));
    CHECK(m.status_valid);
    CHECK_FALSE(m.failure_declared);
    CHECK(m.value == doctest::Approx(5000 * kFt));
}

TEST_CASE("can replay: a CANaerospace ERROR frame replays as a declared failure, NODATA as no data") {
    const std::string text = R"([[bus]]
name = "ins"
kind = "can"
interface = "hg-test-canas-error"
fallback = "loopback"

[[parameter]]
name = "pitch"
source = { bus = "ins", name = "body_pitch_angle" }
)";
    const auto config =
        config::parse_bridge_config(toml::parse(text, std::string_view("error.toml")), "error.toml");
    CanPort port(config.buses[0], 0, true);
    port.bind_input(0, config.parameters[0], *config.parameters[0].source);
    port.start();
    auto peer = can::LoopbackBus::open("hilgate:hg-test-canas-error");
    REQUIRE(peer);
    EventLoop loop;
    RecordingHost host;
    port.attach(loop, host);
    // id 311, node 9: ERROR with error code 0 ("not available") and 7, NODATA; the payload alone cannot tell
    // ERROR 0 from NODATA
    REQUIRE((*peer)->send(frame(311, false, {9, 1, 0, 0, 0, 0, 0, 0})));
    REQUIRE((*peer)->send(frame(311, false, {9, 1, 0, 1, 0, 0, 0, 7})));
    REQUIRE((*peer)->send(frame(311, false, {9, 0, 0, 2})));
    run_until(loop, [&] { return host.measurements.size() >= 3; });
    REQUIRE(host.measurements.size() == 3);

    const replay::RecordedStreams streams(config);
    for (std::size_t i = 0; i < 3; ++i) {
        const auto& live = host.measurements[i];
        // the record keeps the SI value (NaN) and the raw word; replay must say what the live port said
        const auto replayed = streams.measurement({0, live.t_s, live.value, live.raw, 0, 0});
        CAPTURE(i);
        CHECK(std::isnan(replayed.value));
        CHECK(replayed.status_valid == live.status_valid);
        CHECK(replayed.failure_declared == live.failure_declared);
        CHECK(replayed.quantum == live.quantum);
    }
    CHECK(host.measurements[0].failure_declared);
    CHECK(host.measurements[1].failure_declared);
    CHECK_FALSE(host.measurements[2].failure_declared);
    CHECK((host.measurements[1].raw & 0xFFFFFF) == 7);  // the error code is kept
}
