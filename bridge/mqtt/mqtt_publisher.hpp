#pragma once
// Publishes a running bench to an MQTT broker (libmosquitto; topics in topics.hpp) and takes control requests
// from it. Three threads: the engine's frame path only copies samples and transitions into preallocated
// rings (rate gate first; a full ring is counted); a drain thread formats and hands them to libmosquitto;
// a network thread runs libmosquitto's loop: it sends, keeps alive, and reconnects after any failure (a
// broker restart, a refused password, a TLS error: libmosquitto's own loop gives up for good on TLS errors),
// saying each change of state once (connection_log.hpp). Retained status and health are republished on every
// connect. Commands from the broker are queued and run on the engine's thread through the control handler.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/observer.hpp"
#include "bridge/mqtt/connection_log.hpp"
#include "bridge/mqtt/topics.hpp"
#include "bridge/record/spsc_ring.hpp"

struct mosquitto;
struct mosquitto_message;

namespace hilgate::mqtt {

struct MqttCounters {
    std::uint64_t published = 0;      // messages handed to libmosquitto
    std::uint64_t throttled = 0;      // samples the rate gate held back (by design, per parameter)
    std::uint64_t dropped = 0;        // the ring was full (the drain thread fell behind)
    std::uint64_t not_connected = 0;  // messages refused while the broker was away
    std::uint64_t connects = 0;
    std::uint64_t disconnects = 0;
    std::uint64_t commands = 0;
};

class MqttPublisher final : public engine::RunObserver {
  public:
    // A control request line -> its JSON reply (engine::handle_control on the running engine).
    using CommandHandler = std::function<std::string(std::string_view request)>;

    // Connects in the background: a broker that is down now is retried like one that restarts later, and so
    // is one that refuses the credentials or the TLS handshake (the bench runs on; `log` says why, once).
    // Throws ConfigError ([mqtt] file:line) for a TLS file that cannot be read, std::runtime_error for
    // settings libmosquitto refuses. `log` gets one line per connection change (stderr by default).
    // `notify` is called on libmosquitto's thread when commands wait: the owner arranges run_commands() on
    // the engine thread (Engine::post), so a command runs at once even on a bench that receives no samples.
    using Log = std::function<void(const std::string& line)>;
    // A topic (a filter) read besides the commands, subscribed on every connect: each message's payload goes
    // to on_message on libmosquitto's thread (a campaign's system under test saying it reacted).
    struct Subscription {
        std::string topic;
        std::function<void(std::string_view payload)> on_message;
    };
    MqttPublisher(const config::BridgeConfig& bridge, CommandHandler handler, std::function<void()> notify,
                  Log log = {}, Subscription also = {});
    ~MqttPublisher() override;  // publishes "offline", flushes, disconnects
    MqttPublisher(const MqttPublisher&) = delete;
    MqttPublisher& operator=(const MqttPublisher&) = delete;

    void on_sample(const engine::SampleRecord& s) override;
    void on_health(const engine::HealthEvent& e) override;
    void on_fault(std::string_view, std::string_view, bool, double) override {}

    // Runs the commands that arrived (engine thread).
    void run_commands();
    MqttCounters counters() const;
    std::string describe() const;  // "mqtt://host:port, topics hilgate/<bench>/..."
    bool connected() const { return connected_.load(std::memory_order_acquire); }

  private:
    static void on_connect_cb(mosquitto*, void* self, int rc);
    static void on_disconnect_cb(mosquitto*, void* self, int rc);
    static void on_message_cb(mosquitto*, void* self, const mosquitto_message* m);
    static void on_log_cb(mosquitto*, void* self, int level, const char* text);
    void configure();
    void drain_loop();
    void network_loop();
    ConnectFailure failure(int rc, int os_errno) const;
    void wait_to_retry(int attempt);
    void set_error_line(std::string line);
    std::string error_line() const;
    void publish(const std::string& topic, const std::string& payload, int qos, bool retain);
    void publish_retained_state();

    config::MqttConfig config_;
    Topics topics_;
    std::vector<std::string> names_, units_;
    CommandHandler handler_;
    std::function<void()> notify_;
    Log log_;
    Subscription also_;
    ConnectionLog connection_log_;  // network thread only
    int connack_ = 0;               // network thread: the refusal code of the last CONNACK
    bool up_ = false;               // network thread: the broker accepted this connection
    mutable std::mutex error_mutex_;
    std::string error_line_;  // libmosquitto's first error line of this attempt (OpenSSL's reason)
    mosquitto* mosq_ = nullptr;
    RateGate gate_;  // engine thread only
    record::SpscRing<engine::SampleRecord> samples_;
    record::SpscRing<engine::HealthEvent> transitions_;
    std::vector<engine::HealthEvent> health_;  // drain thread: the latest per parameter, for reconnects
    std::atomic<double> last_t_s_{0};
    std::atomic<bool> connected_{false}, republish_{false}, stop_{false}, commands_pending_{false},
        stop_network_{false};
    std::atomic<std::uint64_t> published_{0}, throttled_{0}, dropped_{0}, not_connected_{0}, connects_{0},
        disconnects_{0}, commands_{0};
    std::mutex command_mutex_;
    std::deque<std::string> command_queue_;  // broker thread -> engine thread
    std::mutex wake_mutex_;
    std::condition_variable wake_;
    std::mutex retry_mutex_;
    std::condition_variable retry_wake_;
    std::thread drain_, network_;
};

}  // namespace hilgate::mqtt
