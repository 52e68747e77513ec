#pragma once
// The web console on a running engine: its feed observes the frame path, and its requests (status, inject,
// clear, the state twice a second) run on the engine's thread through engine::handle_control, posted like
// the MQTT commands. One place builds the console for `run` and `demo` (and the tests).
#include <memory>
#include <string>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/engine.hpp"
#include "bridge/web/web_console.hpp"

namespace hilgate::web {

// {"status": <ctl status without its parameters>, "faults": <ctl list's faults>, "detections": [...],
// "verdict": "PASS"} (engine thread; small: the stream's frames carry the parameters).
std::string state_json(engine::Engine& e);

// The console for `web` on engine `e`, its feed added as an observer, bound and started. Throws
// std::runtime_error when the address or token is refused or the port cannot be bound. `poll_state` false:
// no state twice a second (the allocation test counts the frame path's thread, where the ctl code runs).
std::unique_ptr<WebConsole> start_console(engine::Engine& e, const config::BridgeConfig& config,
                                          const config::WebConfig& web, bool poll_state = true);

}  // namespace hilgate::web
