#pragma once
// The live web console (`--web [ADDR:]PORT`, [web]): an embedded HTTP server (cpp-httplib, Debian's
// compiled libcpp-httplib) on worker threads named hg-web, placed on [bench] worker_cpus. It reads the
// engine only through WebFeed's rings (the stream) and through the control handler run on the engine's
// thread (status, inject, clear: the `hilgate ctl` code, posted like MQTT commands). The API is in
// docs/web-console.md.
#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/web/stream_history.hpp"
#include "bridge/web/web_access.hpp"
#include "bridge/web/web_feed.hpp"

namespace httplib {
class Server;
}

namespace hilgate::web {

struct ConsoleLinks {
    // A control request line -> its JSON reply, run on the engine's thread; nullopt when the engine does not
    // answer (the run has ended).
    std::function<std::optional<std::string>(const std::string& request)> control;
    // Asks the engine for a state (status, faults, detections, verdict): it answers through set_state().
    std::function<void()> request_state;
};

struct ConsoleCounters {
    std::uint64_t frames = 0;         // stream frames made
    std::uint64_t clients = 0;        // stream clients connected now
    std::uint64_t clients_total = 0;  // and since the start
    std::uint64_t skipped = 0;        // frames slow clients never got (jumped to the newest)
    std::uint64_t dropped = 0;        // samples and edges the rings refused (console thread behind)
    std::uint64_t edges = 0;          // edges kept (and sent to every client), at most 4,096
    std::uint64_t edges_not_kept = 0;  // and the ones after those
    std::uint64_t refused = 0;        // requests answered 403
};

class WebConsole {
  public:
    WebConsole(const config::WebConfig& web, ListenAddress address, std::string token, std::string config_json,
               std::vector<std::string> models, ConsoleLinks links);
    ~WebConsole();
    WebConsole(const WebConsole&) = delete;
    WebConsole& operator=(const WebConsole&) = delete;

    engine::RunObserver* feed() { return &feed_; }
    // Binds (std::runtime_error when it cannot) and starts the threads.
    void start();
    std::string url() const;  // http://ADDR:PORT/?token=TOKEN
    int port() const { return address_.port; }
    void set_request_state(std::function<void()> f) { links_.request_state = std::move(f); }  // before start()
    void set_state(std::string json);   // any thread
    void finish(std::string end_json);  // the run is over: its verdict, kept for late joiners
    ConsoleCounters counters() const;

  private:
    struct Client;
    void install_routes();
    void produce();
    bool serve_stream(Client& c, const std::function<bool(const char*, std::size_t)>& write);

    config::WebConfig web_;
    ListenAddress address_;
    std::string token_, config_json_;
    ConsoleLinks links_;
    WebFeed feed_;
    std::unique_ptr<httplib::Server> server_;
    std::string page_dir_;
    mutable std::mutex mutex_;  // guards what follows (console threads only, never the engine's)
    std::condition_variable changed_;
    StreamHistory history_;
    EdgeLog edges_;  // every health and fault edge, up to kMaxEdges
    std::string state_, end_;
    std::uint64_t state_version_ = 0;
    std::uint64_t ended_clients_ = 0;  // connected clients that have been sent the end
    ConsoleCounters counters_;
    std::vector<std::string> models_;  // the parameters' models, in /api/config order
    std::atomic<bool> stopping_{false};
    std::thread listener_, producer_;
};

// GET /api/config: the bench's parameters (unit, model, gate k, source, publish targets), the reason bit
// names and the campaign's fault types; what the page needs to label the stream.
std::string console_config_json(const config::BridgeConfig& config, const config::WebConfig& web);

}  // namespace hilgate::web
