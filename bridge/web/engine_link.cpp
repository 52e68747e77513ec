#include "bridge/web/engine_link.hpp"

#include <chrono>
#include <cstdlib>
#include <future>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "bridge/engine/control.hpp"
#include "bridge/engine/summary.hpp"

namespace hilgate::web {

std::string state_json(engine::Engine& e) {
    using Json = nlohmann::ordered_json;
    // Built here, on the frame path's thread, twice a second: no parameters (the stream has them) and no
    // text parsed back. On a bench of 556 parameters the whole status took ~2 ms of that thread, and its
    // parse as much again: that was the console's p99 cost.
    const auto summary = engine::summarise(e);
    Json detections = Json::array();
    for (const auto& f : summary.faults) {
        const auto opt = [](const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); };
        detections.push_back({{"name", f.fault.name},
                              {"target", f.fault.target},
                              {"parameter", f.parameter},
                              {"start_s", f.fault.start_s},
                              {"detected_s", opt(f.detected_s)},
                              {"time_to_detect_s", f.detected_s ? Json(*f.detected_s - f.fault.start_s) : Json(nullptr)},
                              {"recovered_s", opt(f.recovered_s)},
                              {"reasons", f.reasons}});
    }
    Json alarms = Json::array();
    for (const auto& a : summary.false_alarms)
        alarms.push_back({{"parameter", a.parameter}, {"t_s", a.t_s}, {"reasons", a.reasons}});
    return Json{{"status", engine::status_json(e, false)},
                {"faults", engine::faults_json(e)},
                {"detections", detections},
                {"false_alarms", alarms},
                {"verdict", summary.verdict()}}
        .dump();
}

std::unique_ptr<WebConsole> start_console(engine::Engine& e, const config::BridgeConfig& config,
                                          const config::WebConfig& web, bool poll_state) {
    auto address = ListenAddress{web.address == "localhost" ? "127.0.0.1" : web.address, web.port};
    if (!is_ipv4_literal(address.host))
        throw std::runtime_error("web console: the address is an IPv4 literal, got '" + address.host + "'");
    std::string env = web.token_env;
    if (web.token_file.empty() && env.empty() && std::getenv("HILGATE_WEB_TOKEN")) env = "HILGATE_WEB_TOKEN";
    auto token = choose_token(address, web.token_file, env);
    if (!token && web.line > 0) throw config::ConfigError(web.file, web.line, "[web]: " + token.error());
    if (!token) throw std::runtime_error("web console: " + token.error());
    ConsoleLinks links;
    links.control = [&e](const std::string& request) -> std::optional<std::string> {
        auto reply = std::make_shared<std::promise<std::string>>();
        auto answer = reply->get_future();
        e.post([&e, reply, request] { reply->set_value(engine::handle_control(e, request)); });
        try {
            if (answer.wait_for(std::chrono::seconds(2)) != std::future_status::ready) return std::nullopt;
            return answer.get();
        } catch (const std::future_error&) {  // the engine was gone before it ran
            return std::nullopt;
        }
    };
    std::vector<std::string> models;
    for (const auto& p : config.parameters) models.push_back(p.model);
    auto console = std::make_unique<WebConsole>(web, address, *token, console_config_json(config, web),
                                                std::move(models), std::move(links));
    WebConsole* c = console.get();
    // Set after construction: the console outlives none of the engine's posted work (it is destroyed first,
    // on the engine's thread, after the loop stopped running posted work).
    if (poll_state) console->set_request_state([&e, c] { e.post([&e, c] { c->set_state(state_json(e)); }); });
    console->start();
    e.add_observer(console->feed());  // once started: a console that failed to bind leaves no observer behind
    return console;
}

}  // namespace hilgate::web
