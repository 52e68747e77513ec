#include "bridge/mqtt/topics.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace hilgate::mqtt {

namespace {
using Json = nlohmann::ordered_json;
Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }  // JSON has no Inf / NaN
}  // namespace

std::string_view to_string(engine::PublishStatus s) {
    switch (s) {
        case engine::PublishStatus::normal: return "normal";
        case engine::PublishStatus::ncd: return "ncd";
        case engine::PublishStatus::failure_warning: return "failure_warning";
        case engine::PublishStatus::test: return "test";
    }
    return "?";
}

std::string value_payload(const engine::SampleRecord& s, std::string_view unit) {
    return Json{{"value", number(s.decision.value)},
                {"measured", number(s.measured)},
                {"unit", unit},
                {"status", to_string(s.decision.status)},
                {"substituted", s.decision.substituted},
                {"fused", s.decision.fused},  // the substitute came from a [[fusion]] of the other sensors
                {"health", validate::to_string(s.health)},
                {"reasons", validate::reasons_text(s.reasons)},
                {"t_capture_s", s.t_capture_s},
                {"t_publish_ns", s.t_publish_ns}}
        .dump();
}

std::string health_payload(validate::Health h, std::uint16_t reasons, double t_s) {
    return Json{{"health", validate::to_string(h)}, {"reasons", validate::reasons_text(reasons)}, {"t_s", t_s}}.dump();
}

std::string status_payload(bool online, double t_s, std::uint64_t published, std::uint64_t throttled,
                           std::uint64_t dropped) {
    if (!online) return Json{{"state", "offline"}}.dump();
    return Json{{"state", "online"}, {"t_s", t_s}, {"published", published}, {"throttled", throttled},
                {"dropped", dropped}}
        .dump();
}

std::optional<std::string> command_request(const Topics& t, std::string_view topic, std::string_view payload) {
    const std::string prefix = t.base + "/cmd";
    if (!topic.starts_with(prefix)) return std::nullopt;
    const std::string_view rest = topic.substr(prefix.size());
    if (rest.empty()) return std::string(payload);
    if (rest.front() != '/' || rest.size() == 1 || rest.find('/', 1) != std::string_view::npos) return std::nullopt;
    std::string request(rest.substr(1));
    if (!payload.empty()) request += " " + std::string(payload);
    return request;
}

}  // namespace hilgate::mqtt
