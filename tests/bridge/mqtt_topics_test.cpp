// The MQTT side's pure parts: topic names, JSON payloads (parsed back), command topics -> control requests,
// and the per-parameter rate gate.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>
#include <limits>

#include "bridge/mqtt/topics.hpp"

using namespace hilgate;

TEST_CASE("mqtt: topics of a bench") {
    const mqtt::Topics t{"hilgate/bench-a"};
    CHECK(t.value("pressure_altitude") == "hilgate/bench-a/pressure_altitude");
    CHECK(t.health("pressure_altitude") == "hilgate/bench-a/pressure_altitude/health");
    CHECK(t.status() == "hilgate/bench-a/status");
    CHECK(t.commands() == "hilgate/bench-a/cmd/#");
}

TEST_CASE("mqtt: the value payload carries the decision, the unit and both times; no Inf in JSON") {
    engine::SampleRecord s{};
    s.parameter = 0;
    s.t_capture_s = 12.5;
    s.t_publish_ns = 1'700'000'000'000'000'123;
    s.measured = 1500.25;
    s.health = validate::Health::failed;
    s.reasons = validate::kResidual | validate::kStale;
    s.decision = {1499.5, engine::PublishStatus::ncd, true, true};
    s.sigma = std::numeric_limits<double>::infinity();
    const auto j = nlohmann::json::parse(mqtt::value_payload(s, "m"));
    CHECK(j["value"] == 1499.5);
    CHECK(j["measured"] == 1500.25);
    CHECK(j["unit"] == "m");
    CHECK(j["status"] == "ncd");
    CHECK(j["substituted"] == true);
    CHECK(j["fused"] == true);
    CHECK(j["health"] == "FAILED");
    CHECK(j["reasons"] == "residual+stale");
    CHECK(j["t_capture_s"] == 12.5);
    CHECK(j["t_publish_ns"] == 1'700'000'000'000'000'123);
    s.decision.value = std::numeric_limits<double>::quiet_NaN();
    CHECK(nlohmann::json::parse(mqtt::value_payload(s, "m"))["value"].is_null());
    CHECK(nlohmann::json::parse(mqtt::status_payload(false, 0, 0, 0, 0))["state"] == "offline");
    const auto h = nlohmann::json::parse(mqtt::health_payload(validate::Health::suspect, validate::kParity, 3.25));
    CHECK(h["health"] == "SUSPECT");
    CHECK(h["reasons"] == "parity");
}

TEST_CASE("mqtt: command topics become control requests of this bench only") {
    const mqtt::Topics t{"hilgate/bench-a"};
    CHECK(mqtt::command_request(t, "hilgate/bench-a/cmd/inject", "target=baro.altitude_m type=bias value=50") ==
          "inject target=baro.altitude_m type=bias value=50");
    CHECK(mqtt::command_request(t, "hilgate/bench-a/cmd/clear", "") == "clear");
    CHECK(mqtt::command_request(t, "hilgate/bench-a/cmd", "status") == "status");
    CHECK_FALSE(mqtt::command_request(t, "hilgate/bench-b/cmd/clear", ""));
    CHECK_FALSE(mqtt::command_request(t, "hilgate/bench-a/cmdx", "status"));
    CHECK_FALSE(mqtt::command_request(t, "hilgate/bench-a/cmd/a/b", ""));
    CHECK_FALSE(mqtt::command_request(t, "hilgate/bench-a/cmd/", ""));
}

TEST_CASE("mqtt: the rate gate passes one sample per period per parameter, and every health change") {
    mqtt::RateGate gate(2, 10.0);  // 100 ms
    engine::SampleRecord s{};
    const auto at = [&](std::size_t p, std::int64_t ms, validate::Health h = validate::Health::ok) {
        s.parameter = p;
        s.t_publish_ns = ms * 1'000'000;
        s.health = h;
        return gate.pass(s);
    };
    CHECK(at(0, 0));
    CHECK_FALSE(at(0, 50));
    CHECK(at(1, 50));  // parameters are independent
    CHECK_FALSE(at(0, 99));
    CHECK(at(0, 100));
    CHECK(at(0, 120, validate::Health::suspect));  // a change goes out at once
    CHECK_FALSE(at(0, 150, validate::Health::suspect));
    CHECK_FALSE(at(5, 1000));  // an index beyond the configuration
}
