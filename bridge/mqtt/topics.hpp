#pragma once
// The MQTT side of a bench, pure: topic names, JSON payloads, the per-parameter rate gate, and command topics
// turned into control requests. The publisher (mqtt_publisher.hpp) is the shell around these.
//   <prefix>/<bench>/<parameter>          {"value","measured","unit","status","health","reasons","t_capture_s",
//                                          "t_publish_ns"}  QoS 0, at most rate_hz per parameter
//   <prefix>/<bench>/<parameter>/health   {"health","reasons","t_s"}  retained, on every transition
//   <prefix>/<bench>/status               {"state":"online",...} retained heartbeat; last will {"state":"offline"}
//   <prefix>/<bench>/cmd/<verb>           payload = arguments: a control request (status, list, inject, clear)
//   <prefix>/<bench>/reply                the control reply (JSON), QoS 1
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bridge/engine/observer.hpp"

namespace hilgate::mqtt {

std::string_view to_string(engine::PublishStatus s);

struct Topics {
    std::string base;  // <prefix>/<bench>
    std::string status() const { return base + "/status"; }
    std::string commands() const { return base + "/cmd/#"; }
    std::string reply() const { return base + "/reply"; }
    std::string value(std::string_view parameter) const { return base + "/" + std::string(parameter); }
    std::string health(std::string_view parameter) const { return value(parameter) + "/health"; }
};

std::string value_payload(const engine::SampleRecord& s, std::string_view unit);
std::string health_payload(validate::Health h, std::uint16_t reasons, double t_s);
std::string status_payload(bool online, double t_s, std::uint64_t published, std::uint64_t throttled,
                           std::uint64_t dropped);

// A message on <base>/cmd/<verb> (or <base>/cmd with the whole request as payload) -> the control request line
// "<verb> <payload>"; nullopt for a topic that is not a command of this bench.
std::optional<std::string> command_request(const Topics& t, std::string_view topic, std::string_view payload);

// At most one sample per period per parameter (by publish time), and always one whose health changed.
class RateGate {
public:
    RateGate(std::size_t parameters, double rate_hz)
        : period_ns_(static_cast<std::int64_t>(1e9 / rate_hz)), last_ns_(parameters, INT64_MIN / 2),
          last_health_(parameters, validate::Health::ok) {}
    bool pass(const engine::SampleRecord& s) {
        if (s.parameter >= last_ns_.size()) return false;
        const bool changed = s.health != last_health_[s.parameter];
        if (!changed && s.t_publish_ns - last_ns_[s.parameter] < period_ns_) return false;
        last_ns_[s.parameter] = s.t_publish_ns;
        last_health_[s.parameter] = s.health;
        return true;
    }

private:
    std::int64_t period_ns_;
    std::vector<std::int64_t> last_ns_;
    std::vector<validate::Health> last_health_;
};

}  // namespace hilgate::mqtt
