#include "bridge/mqtt/mqtt_publisher.hpp"

#include <mosquitto.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <iostream>
#include <mutex>
#include <stdexcept>

#include "bridge/config/config_error.hpp"
#include "drivers/sched/placement.hpp"

namespace hilgate::mqtt {

namespace {

constexpr std::size_t kSampleRing = 1 << 14;  // at 10 Hz x 100 parameters, over 16 s of backlog
constexpr std::size_t kHealthRing = 1024;

void check(int rc, const std::string& what) {
    if (rc != MOSQ_ERR_SUCCESS) throw std::runtime_error("mqtt: " + what + ": " + mosquitto_strerror(rc));
}

const char* or_null(const std::string& s) {
    return s.empty() ? nullptr : s.c_str();
}

// "OpenSSL Error[0]: error:0A000086:SSL routines::certificate verify failed" -> "certificate verify failed".
std::string openssl_reason(const std::string& line) {
    const auto colon = line.rfind(':');
    if (colon == std::string::npos || line.find("OpenSSL") == std::string::npos) return line;
    const auto start = line.find_first_not_of(' ', colon + 1);
    return start == std::string::npos ? line : line.substr(start);
}

}  // namespace

MqttPublisher::MqttPublisher(const config::BridgeConfig& bridge, CommandHandler handler,
                             std::function<void()> notify, Log log, Subscription also)
    : config_(*bridge.mqtt),
      topics_{bridge.mqtt->topic_prefix + "/" + bridge.mqtt->bench},
      handler_(std::move(handler)),
      notify_(std::move(notify)),
      log_(log ? std::move(log)
               : Log([](const std::string& line) { std::cerr << "hilgate: " << line << std::endl; })),
      also_(std::move(also)),
      connection_log_(bridge.mqtt->host + ":" + std::to_string(bridge.mqtt->port)),
      gate_(bridge.parameters.size(), bridge.mqtt->rate_hz),
      samples_(kSampleRing),
      transitions_(kHealthRing),
      health_(bridge.parameters.size()) {
    for (const auto& p : bridge.parameters) {
        names_.push_back(p.name);
        units_.push_back(p.unit);
    }
    for (std::size_t i = 0; i < health_.size(); ++i)
        health_[i] = {i, {0, validate::Health::ok, validate::Health::ok, 0}};
    static std::once_flag init;
    std::call_once(init, [] { mosquitto_lib_init(); });
    mosq_ = mosquitto_new(config_.client_id.c_str(), true, this);
    if (!mosq_) throw std::runtime_error("mqtt: cannot create a client");
    try {
        configure();
    } catch (...) {
        mosquitto_destroy(mosq_);
        throw;
    }
    drain_ = std::thread([this] {
        sched::enter_worker_thread("hg-mqtt-out");
        drain_loop();
    });
    network_ = std::thread([this] {
        sched::enter_worker_thread("hg-mqtt-net");
        network_loop();
    });
}

void MqttPublisher::configure() {
    mosquitto_connect_callback_set(mosq_, on_connect_cb);
    mosquitto_disconnect_callback_set(mosq_, on_disconnect_cb);
    mosquitto_message_callback_set(mosq_, on_message_cb);
    mosquitto_log_callback_set(mosq_, on_log_cb);
    check(mosquitto_threaded_set(mosq_, true), "threads");  // our network thread runs mosquitto_loop
    if (!config_.username.empty())
        check(mosquitto_username_pw_set(mosq_, config_.username.c_str(), or_null(config_.password)),
              "credentials");
    if (config_.tls()) {
        check(mosquitto_tls_set(mosq_, or_null(config_.tls_ca_file), or_null(config_.tls_ca_dir),
                                or_null(config_.tls_cert_file), or_null(config_.tls_key_file), nullptr),
              "TLS files");
        check(mosquitto_tls_insecure_set(mosq_, config_.tls_insecure), "tls_insecure");
    }
    const std::string offline = status_payload(false, 0, 0, 0, 0);
    check(mosquitto_will_set(mosq_, topics_.status().c_str(), static_cast<int>(offline.size()),
                             offline.data(), 1, true),
          "last will");
}

MqttPublisher::~MqttPublisher() {
    stop_.store(true);
    wake_.notify_one();
    if (drain_.joinable()) drain_.join();  // the drain thread publishes "offline" last
    {
        const std::lock_guard lock(retry_mutex_);
        stop_network_.store(true);
    }
    retry_wake_.notify_all();
    if (network_.joinable()) network_.join();  // it sends what is queued, then disconnects
    mosquitto_destroy(mosq_);
}

// One connection after another until the publisher stops: every failure is retried (1 s, 2 s, ... 5 s apart).
void MqttPublisher::network_loop() {
    int attempt = 0;
    bool open = false, started = false;
    while (!stop_network_.load()) {
        int rc = MOSQ_ERR_SUCCESS;
        if (!open) {
            connack_ = 0;
            set_error_line({});
            errno = 0;
            // connect_async only once: it remakes the socket pair that other threads' publishes write to.
            rc = started ? mosquitto_reconnect_async(mosq_)
                         : mosquitto_connect_async(mosq_, config_.host.c_str(), config_.port,
                                                   config_.keepalive_s);
            started = true;
            open = rc == MOSQ_ERR_SUCCESS;
        }
        if (open) {
            errno = 0;
            rc = mosquitto_loop(mosq_, 1000, 1);  // publishes wake it early (libmosquitto's socket pair)
        }
        if (rc == MOSQ_ERR_SUCCESS) {
            if (up_) attempt = 0;
            continue;
        }
        const int os_errno = errno;
        open = false;
        connected_.store(false, std::memory_order_release);
        if (up_) disconnects_.fetch_add(1);
        if (auto line = connection_log_.failed(failure(rc, os_errno), up_)) log_(*line);
        up_ = false;
        wait_to_retry(++attempt);
    }
    if (!open) return;
    mosquitto_disconnect(mosq_);
    for (int i = 0; i < 20 && mosquitto_loop(mosq_, 100, 1) == MOSQ_ERR_SUCCESS; ++i) {
    }
}

ConnectFailure MqttPublisher::failure(int rc, int os_errno) const {
    const std::string tls_error = error_line();
    if (connack_ != 0) return {ConnectFailure::Kind::refused, connack_, {}};
    // libmosquitto sets EPROTO for a TLS session that failed; OpenSSL's reason came through the log callback.
    if (rc == MOSQ_ERR_TLS ||
        (config_.tls() && (!tls_error.empty() || (rc == MOSQ_ERR_ERRNO && os_errno == EPROTO))))
        return {ConnectFailure::Kind::tls, 0,
                tls_error.empty() ? "the TLS session failed" : openssl_reason(tls_error)};
    if (rc == MOSQ_ERR_CONN_LOST)
        return {ConnectFailure::Kind::network, 0, "the broker closed the connection"};
    if (os_errno != 0) return {ConnectFailure::Kind::network, 0, std::strerror(os_errno)};
    std::string text = mosquitto_strerror(rc);
    if (!text.empty() && text.back() == '.') text.pop_back();
    return {ConnectFailure::Kind::network, 0, text};
}

void MqttPublisher::set_error_line(std::string line) {
    const std::lock_guard lock(error_mutex_);
    error_line_ = std::move(line);
}

std::string MqttPublisher::error_line() const {
    const std::lock_guard lock(error_mutex_);
    return error_line_;
}

void MqttPublisher::wait_to_retry(int attempt) {
    std::unique_lock lock(retry_mutex_);
    retry_wake_.wait_for(lock, std::chrono::seconds(std::min(attempt, 5)),
                         [this] { return stop_network_.load(); });
}

void MqttPublisher::on_sample(const engine::SampleRecord& s) {
    last_t_s_.store(s.t_capture_s, std::memory_order_relaxed);
    if (!gate_.pass(s)) {
        throttled_.fetch_add(1, std::memory_order_relaxed);
        return;
    }
    if (!samples_.push(s)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

void MqttPublisher::on_health(const engine::HealthEvent& e) {
    if (!transitions_.push(e)) dropped_.fetch_add(1, std::memory_order_relaxed);
    wake_.notify_one();  // health goes out now, not at the next drain
}

void MqttPublisher::run_commands() {
    if (!commands_pending_.exchange(false)) return;
    std::deque<std::string> requests;
    {
        const std::lock_guard lock(command_mutex_);
        requests.swap(command_queue_);
    }
    for (const auto& r : requests) {
        commands_.fetch_add(1, std::memory_order_relaxed);
        publish(topics_.reply(), handler_(r), 1, false);
    }
}

void MqttPublisher::publish(const std::string& topic, const std::string& payload, int qos, bool retain) {
    if (!connected_.load(std::memory_order_acquire)) {
        not_connected_.fetch_add(1, std::memory_order_relaxed);
        return;
    }
    const int rc = mosquitto_publish(mosq_, nullptr, topic.c_str(), static_cast<int>(payload.size()),
                                     payload.data(), qos, retain);
    (rc == MOSQ_ERR_SUCCESS ? published_ : not_connected_).fetch_add(1, std::memory_order_relaxed);
}

void MqttPublisher::publish_retained_state() {
    publish(topics_.status(),
            status_payload(true, last_t_s_.load(), published_.load(), throttled_.load(), dropped_.load()), 1,
            true);
    for (const auto& h : health_)
        publish(topics_.health(names_[h.parameter]),
                health_payload(h.transition.to, h.transition.reasons, h.transition.t_s), 1, true);
}

void MqttPublisher::drain_loop() {
    using Clock = std::chrono::steady_clock;
    const auto heartbeat =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config_.heartbeat_s));
    auto next_beat = Clock::now();
    while (!stop_.load()) {
        if (republish_.exchange(false)) publish_retained_state();
        transitions_.drain(kHealthRing, [&](const engine::HealthEvent& e) {
            if (e.parameter >= health_.size()) return;
            health_[e.parameter] = e;
            publish(topics_.health(names_[e.parameter]),
                    health_payload(e.transition.to, e.transition.reasons, e.transition.t_s), 1, true);
        });
        samples_.drain(kSampleRing, [&](const engine::SampleRecord& s) {
            publish(topics_.value(names_[s.parameter]), value_payload(s, units_[s.parameter]), 0, false);
        });
        if (Clock::now() >= next_beat) {
            publish(
                topics_.status(),
                status_payload(true, last_t_s_.load(), published_.load(), throttled_.load(), dropped_.load()),
                1, true);
            next_beat += heartbeat;
            if (next_beat < Clock::now()) next_beat = Clock::now() + heartbeat;
        }
        std::unique_lock lock(wake_mutex_);
        wake_.wait_for(lock, std::chrono::milliseconds(20));
    }
    publish(topics_.status(), status_payload(false, 0, 0, 0, 0), 1, true);
}

void MqttPublisher::on_connect_cb(mosquitto* m, void* self, int rc) {
    auto* p = static_cast<MqttPublisher*>(self);
    if (rc != 0) {  // refused (credentials, ...): the network loop says why and retries
        p->connack_ = rc;
        return;
    }
    p->up_ = true;
    if (auto line = p->connection_log_.connected()) p->log_(*line);
    p->connected_.store(true, std::memory_order_release);
    p->connects_.fetch_add(1);
    if (p->config_.commands) mosquitto_subscribe(m, nullptr, p->topics_.commands().c_str(), 1);
    if (!p->also_.topic.empty()) mosquitto_subscribe(m, nullptr, p->also_.topic.c_str(), 1);
    p->republish_.store(true);  // retained status and health again: the broker may have lost them
    p->wake_.notify_one();
}

void MqttPublisher::on_disconnect_cb(mosquitto*, void* self, int) {
    static_cast<MqttPublisher*>(self)->connected_.store(false, std::memory_order_release);
}

void MqttPublisher::on_log_cb(mosquitto*, void* self, int level, const char* text) {
    auto* p = static_cast<MqttPublisher*>(self);
    // libmosquitto logs OpenSSL's reasons as errors: the first of an attempt is the one to report.
    if (!(level & MOSQ_LOG_ERR) || !text) return;
    const std::lock_guard lock(p->error_mutex_);  // it may log from a publishing thread too
    if (p->error_line_.empty()) p->error_line_ = text;
}

void MqttPublisher::on_message_cb(mosquitto*, void* self, const mosquitto_message* m) {
    auto* p = static_cast<MqttPublisher*>(self);
    const std::string_view payload(static_cast<const char*>(m->payload),
                                   static_cast<std::size_t>(m->payloadlen));
    bool also = false;
    if (!p->also_.topic.empty() && mosquitto_topic_matches_sub(p->also_.topic.c_str(), m->topic, &also) == 0 && also) {
        p->also_.on_message(payload);
        return;
    }
    auto request = command_request(p->topics_, m->topic, payload);
    if (!request) return;
    {
        const std::lock_guard lock(p->command_mutex_);
        if (p->command_queue_.size() >= 64) {  // a flood of commands: refuse, counted
            p->dropped_.fetch_add(1);
            return;
        }
        p->command_queue_.push_back(std::move(*request));
    }
    p->commands_pending_.store(true, std::memory_order_release);
    if (p->notify_) p->notify_();
}

MqttCounters MqttPublisher::counters() const {
    return {published_.load(), throttled_.load(),   dropped_.load(), not_connected_.load(),
            connects_.load(),  disconnects_.load(), commands_.load()};
}

std::string MqttPublisher::describe() const {
    return std::string(config_.tls() ? "mqtts://" : "mqtt://") + config_.host + ":" +
           std::to_string(config_.port) + ", topics " + topics_.base + "/<parameter>, " + topics_.status() +
           (config_.commands ? ", commands on " + topics_.commands() : "");
}

}  // namespace hilgate::mqtt
