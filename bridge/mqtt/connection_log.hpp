#pragma once
// What the bench engineer reads about the broker connection: a line when it is up, a line when it is lost,
// and while it stays down one line per kind of reason (refused, TLS, network), never one per retry; each
// reason says what to check. Pure.
#include <optional>
#include <string>
#include <string_view>

namespace hilgate::mqtt {

// Why a connection attempt ended, as the network thread saw it.
struct ConnectFailure {
    enum class Kind { refused, tls, network } kind = Kind::network;
    int connack = 0;     // refused: the broker's CONNACK return code (MQTT 3.1.1: 1..5)
    std::string detail;  // tls: OpenSSL's message; network: the system's or libmosquitto's
};

// The reason in words with what to look at ("not authorised (check username and password ...)").
std::string explain(const ConnectFailure& f);

class ConnectionLog {
  public:
    explicit ConnectionLog(std::string broker) : broker_(std::move(broker)) {}
    // Each returns the line to print, or nothing when it would say no more than the lines before.
    std::optional<std::string> connected();
    // `was_connected`: the connection was up (lost) rather than being set up (failed).
    std::optional<std::string> failed(const ConnectFailure& f, bool was_connected);

  private:
    std::string broker_;  // "127.0.0.1:1883"
    bool up_ = false;
    unsigned said_ = 0;  // the failure kinds said since the connection was last up (a bit per Kind)
};

}  // namespace hilgate::mqtt
