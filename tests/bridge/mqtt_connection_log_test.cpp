// The lines a bench engineer reads about the MQTT connection: the CONNACK codes of MQTT 3.1.1 (section
// 3.2.2.3) in words with what to check, one line per state change, not one per retry.
#include <doctest/doctest.h>

#include <string>

#include "bridge/mqtt/connection_log.hpp"

using namespace hilgate::mqtt;

namespace {

bool contains(const std::string& s, std::string_view part) {
    return s.find(part) != std::string::npos;
}

ConnectFailure refused(int code) {
    return {ConnectFailure::Kind::refused, code, {}};
}
ConnectFailure network(std::string why) {
    return {ConnectFailure::Kind::network, 0, std::move(why)};
}
ConnectFailure tls(std::string why) {
    return {ConnectFailure::Kind::tls, 0, std::move(why)};
}

}  // namespace

TEST_CASE("mqtt connection log: refusals name what to check") {
    // 4 = bad user name or password, 5 = not authorized (what mosquitto 2.0 answers a wrong password with)
    CHECK(contains(explain(refused(4)), "bad user name or password"));
    CHECK(contains(explain(refused(4)), "password_env"));
    CHECK(contains(explain(refused(5)), "not authorised"));
    CHECK(contains(explain(refused(5)), "username and password"));
    CHECK(contains(explain(refused(2)), "client_id"));  // identifier rejected
    CHECK(contains(explain(refused(1)), "protocol version"));
    CHECK(explain(refused(9)) == "refused with code 9");
    // OpenSSL's reason for an untrusted broker points at the CA keys; a broker's alert at the client
    // certificate.
    CHECK(contains(explain(tls("certificate verify failed")), "tls_ca_file"));
    CHECK(contains(explain(tls("tlsv13 alert certificate required")), "tls_cert_file"));
    CHECK(explain(network("Connection refused")) == "Connection refused");
}

TEST_CASE("mqtt connection log: one line per change, not per retry") {
    ConnectionLog log("127.0.0.1:1883");
    // A broker that is not there yet: said once, the retries are quiet.
    const auto first = log.failed(network("Connection refused"), false);
    REQUIRE(first);
    CHECK(*first ==
          "mqtt: cannot connect to 127.0.0.1:1883: Connection refused; the bench runs on and retries");
    CHECK_FALSE(log.failed(network("Connection refused"), false));
    CHECK_FALSE(log.failed(network("Broken pipe"), false));  // the same kind of reason says nothing new
    // It comes up and refuses the password: a new reason, said once.
    const auto no = log.failed(refused(5), false);
    REQUIRE(no);
    CHECK(no->starts_with("mqtt: 127.0.0.1:1883 refused the connection: not authorised"));
    CHECK_FALSE(log.failed(refused(5), false));
    // Fixed: connected, said once.
    CHECK(log.connected() == std::optional<std::string>("mqtt: connected to 127.0.0.1:1883"));
    CHECK_FALSE(log.connected());
    // A restart: lost (said), the refused reconnects while it is down (quiet), connected again (said).
    const auto lost = log.failed(network("the broker closed the connection"), true);
    REQUIRE(lost);
    CHECK(contains(*lost, "connection to 127.0.0.1:1883 lost: the broker closed the connection"));
    CHECK_FALSE(log.failed(network("Connection refused"), false));
    CHECK(log.connected());
    // After a connection the same reason as before is news again.
    CHECK(log.failed(refused(5), false));
}
