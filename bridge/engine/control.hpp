#pragma once
// Run-time control of a running engine (`hilgate ctl`), over a Unix socket (mode 0660): one request line in,
// one JSON line out, then the connection closes.
//   status              parameters (health, values, ratios) and bus counters
//   list                the fault windows, with which are active now
//   inject KEY=VALUE... a fault with the keys of a [[fault]] entry (target, type, value, ...); start_s and
//                       for_s are relative to now (default: now, until cleared)
//   clear               removes every fault injected at run time
//   snapshot            the full status table as text
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace hilgate::engine {

class Engine;
class EventLoop;

std::string handle_control(Engine& engine, std::string_view request);

// The replies' parts as JSON (engine thread). Without `parameters` (hundreds on a big bench, the costly part),
// status is the buses, stimuli and observers: the web console's state twice a second, beside its stream.
nlohmann::ordered_json status_json(const Engine& engine, bool parameters = true);
nlohmann::ordered_json faults_json(const Engine& engine);  // list's "faults"

// Listens on `path` and serves requests from the loop; the socket file is removed on destruction.
class ControlServer {
public:
    ControlServer(const std::string& path, Engine& engine, EventLoop& loop);
    ~ControlServer();
    ControlServer(const ControlServer&) = delete;
    ControlServer& operator=(const ControlServer&) = delete;

private:
    void accept_client();
    std::string path_;
    Engine& engine_;
    EventLoop& loop_;
    int listen_fd_ = -1;
};

}  // namespace hilgate::engine
