#include "bridge/mqtt/connection_log.hpp"

namespace hilgate::mqtt {

namespace {

constexpr std::string_view kCredentials = "check username and password / password_env";

std::string refusal(int connack) {
    // MQTT 3.1.1 section 3.2.2.3, the CONNACK return codes.
    switch (connack) {
        case 1:
            return "unacceptable protocol version (the broker does not speak MQTT 3.1.1)";
        case 2:
            return "client identifier rejected (check client_id)";
        case 3:
            return "server unavailable";
        case 4:
            return "bad user name or password (" + std::string(kCredentials) + ")";
        case 5:
            return "not authorised (" + std::string(kCredentials) +
                   ", and the broker's password_file and ACL)";
        default:
            return "refused with code " + std::to_string(connack);
    }
}

std::string tls_advice(std::string_view detail) {
    if (detail.find("certificate verify failed") != std::string_view::npos)
        return "check tls_ca_file / tls_ca_dir (the CA that signed the broker's certificate) and that the "
               "certificate names the host (tls_insecure skips the name check)";
    if (detail.find("alert") != std::string_view::npos)  // the broker ended the handshake
        return "the broker refused the handshake: check tls_cert_file / tls_key_file (a client certificate "
               "its "
               "CA signed) and the broker's TLS settings";
    return "check the tls_* keys and the broker's TLS listener";
}

}  // namespace

std::string explain(const ConnectFailure& f) {
    switch (f.kind) {
        case ConnectFailure::Kind::refused:
            return refusal(f.connack);
        case ConnectFailure::Kind::tls:
            return "TLS: " + (f.detail.empty() ? std::string("handshake failed") : f.detail) + " (" +
                   tls_advice(f.detail) + ")";
        case ConnectFailure::Kind::network:
            break;
    }
    return f.detail.empty() ? std::string("no connection") : f.detail;
}

std::optional<std::string> ConnectionLog::connected() {
    if (up_) return std::nullopt;
    up_ = true;
    said_ = 0;
    return "mqtt: connected to " + broker_;
}

std::optional<std::string> ConnectionLog::failed(const ConnectFailure& f, bool was_connected) {
    const unsigned bit = 1u << static_cast<unsigned>(f.kind);
    const bool lost = was_connected && up_;
    up_ = false;
    if (lost) {
        said_ = bit;
        return "mqtt: connection to " + broker_ + " lost: " + explain(f) +
               "; the bench runs on and reconnects";
    }
    if (said_ & bit) return std::nullopt;
    said_ |= bit;
    if (f.kind == ConnectFailure::Kind::refused)
        return "mqtt: " + broker_ + " refused the connection: " + explain(f) +
               "; the bench runs on and retries";
    return "mqtt: cannot connect to " + broker_ + ": " + explain(f) + "; the bench runs on and retries";
}

}  // namespace hilgate::mqtt
