// Stimulus devices behind Modbus: the profile's register expressions checked at their line, and one Session
// driving the shipped Modbus profile against hilgate's own Modbus server (real libmodbus on loopback).
#include <doctest/doctest.h>

#include "bridge/config/config_error.hpp"
#include "bridge/stimulus/modbus_link.hpp"
#include "bridge/stimulus/profile.hpp"
#include "drivers/libmodbus/server.hpp"

using namespace hilgate;
using namespace hilgate::stimulus;

namespace {

constexpr std::string_view kModbus = R"(name = "m"
transport = "modbus"
control = "coil:0 = 1"
safe = ["coil:0 = 0"]
[[quantity]]
name = "p"
truth = "static_pressure_pa"
unit = "hPa"
set = "holding:0:f32 = {value}"
measure = "input:0:f32"
)";

std::string error_of(std::string_view text) {
    try {
        parse_profile(text, "m.toml");
    } catch (const config::ConfigError& e) {
        return e.what();
    }
    return "";
}

std::string with(std::string_view from, std::string_view to) {
    std::string s(kModbus);
    s.replace(s.find(from), from.size(), to);
    return s;
}

modbus::MapEntry entry(std::string name, modbus::Table table, std::uint16_t address, modbus::ValueType type) {
    modbus::MapEntry e;
    e.name = std::move(name);
    e.table = table;
    e.address = address;
    e.type = type;
    return e;
}

}  // namespace

TEST_CASE("a Modbus profile's commands are register expressions, each checked at its line") {
    const Profile p = parse_profile(kModbus, "m.toml");
    CHECK(p.transport == Transport::modbus);
    CHECK(p.default_port == 502);
    CHECK(error_of(with("holding:0:f32 = {value}", "holding:0:float = {value}")).find("m.toml:9:") == 0);
    CHECK(error_of(with("holding:0:f32 = {value}", "holding:0:float = {value}")).find("type is one of") !=
          std::string::npos);
    CHECK(error_of(with("input:0:f32", "holding:0:f32 = 1")).find("m.toml:10:") == 0);
    CHECK(error_of(with("input:0:f32", "holding:0:f32 = 1")).find("is a query") != std::string::npos);
    CHECK(error_of(with("input:0:f32", "input:0:f32 = 1")).find("read-only") != std::string::npos);
    CHECK(error_of(with("coil:0 = 1", "coil:0")).find("m.toml:3:") == 0);
    CHECK(error_of(with("safe = [\"coil:0 = 0\"]", "safe = [\"coil:0 = 0\", \"input:3 = 1\"]")).find("read-only") !=
          std::string::npos);
    CHECK(error_of(with("transport = \"modbus\"", "transport = \"modbus\"\nerror_query = \"SYST:ERR?\"")).find(
              "for SCPI profiles") != std::string::npos);
    CHECK(error_of(with("transport = \"modbus\"", "transport = \"vxi11\"")).find("transport is") != std::string::npos);
    // The same commands are fine text for a SCPI profile: the transport decides what they are.
    CHECK(parse_profile(with("transport = \"modbus\"", ""), "s.toml").transport == Transport::scpi);
}

TEST_CASE("one session drives the shipped Modbus profile: rate, control, set-point verified, measure, status, "
          "safe state; an exception response is the device refusing") {
    using modbus::Table;
    using modbus::ValueType;
    modbus::ModbusServer server({entry("sp", Table::holding, 0, ValueType::f32),
                                 entry("rate", Table::holding, 2, ValueType::f32),
                                 entry("alarms", Table::holding, 10, ValueType::u16),
                                 entry("measured", Table::input, 0, ValueType::f32),
                                 entry("status", Table::input, 10, ValueType::u16),
                                 entry("control", Table::coil, 0, ValueType::boolean),
                                 entry("vent", Table::coil, 1, ValueType::boolean),
                                 entry("vented", Table::discrete, 1, ValueType::boolean)});
    REQUIRE(server.start_tcp({.bind = "127.0.0.1", .port = 0}));
    REQUIRE(server.set("alarms", 7));
    const Profile profile = load_profile("modbus-pressure-controller");
    auto link = open_modbus_link(modbus::TcpEndpoint{"127.0.0.1", server.tcp_port()}, 1,
                                 std::chrono::milliseconds(profile.timeout_ms));
    REQUIRE(link);
    std::vector<std::string> said;
    Session session(profile, **link, [&](TrafficKind, std::string_view t) { said.emplace_back(t); });
    REQUIRE(session.start({12.5}));
    CHECK(server.get("alarms") == 0);  // init
    CHECK(server.get("rate") == 12.5);
    CHECK(server.get("control") == 1);

    REQUIRE(session.command(0, 950.123));
    CHECK(server.get("sp").value() == doctest::Approx(950.12).epsilon(1e-6));  // rounded to the resolution
    CHECK(std::find(said.begin(), said.end(), "holding:0:f32") != said.end());  // and read back

    REQUIRE(server.set("measured", 949.5));
    REQUIRE(server.set("status", 1));
    CHECK(session.measure(0)->value == 949.5);
    CHECK(session.status().value() == 1);

    server.set_faults({.exception_code = 3});
    const auto refused = session.command(0, 900);
    REQUIRE(!refused);
    CHECK(refused.error().kind == ErrorKind::device_error);
    server.set_faults({.no_response = true});
    const auto silent = session.measure(0);
    REQUIRE(!silent);
    CHECK(silent.error().kind == ErrorKind::no_answer);
    server.set_faults({});

    REQUIRE(server.set("vented", 1));
    const auto safe = session.safe();
    REQUIRE(safe);
    CHECK(*safe);  // discrete:1 answered 1, the profile's safe_reply
    CHECK(server.get("control") == 0);
    CHECK(server.get("vent") == 1);
}
