#pragma once
// The web console's access rules, pure so they are tested without a socket: where it listens, which
// Host and Origin headers are its own (a DNS-rebinding page sends a foreign one), and the bearer token
// that every mutating call carries.
#include <string>
#include <string_view>
#include <tl/expected.hpp>

namespace hilgate::web {

struct ListenAddress {
    std::string host = "127.0.0.1";  // an IPv4 literal ("localhost" is read as 127.0.0.1)
    int port = 0;                    // 0: any free port (tests)
};

// "[ADDR:]PORT" as `--web` takes it: "8080", "127.0.0.1:8080", "0.0.0.0:8080", "localhost:0".
tl::expected<ListenAddress, std::string> parse_listen_address(std::string_view text);
bool is_ipv4_literal(std::string_view host);
bool is_loopback(std::string_view host);  // 127.0.0.0/8

// The Host header names the console: on loopback 127.0.0.1 or localhost with its port; on one address that
// address; on 0.0.0.0 any IPv4 literal with its port. A name (what DNS rebinding needs) is refused.
bool host_allowed(std::string_view host_header, const ListenAddress& bound);
// An Origin, when the browser sends one, is http://<an allowed Host>; "null" and other schemes are refused.
bool origin_allowed(std::string_view origin_header, const ListenAddress& bound);
// `Authorization: Bearer TOKEN`, compared in constant time.
bool bearer_matches(std::string_view authorization_header, std::string_view token);

// 32 hex characters from the kernel's random source.
std::string random_token();
// The run's token: the first line of token_file, or token_env's value, or a random one. A non-loopback
// address without either is refused: the token then has to be the operator's, not printed on a terminal
// someone else may read. The error says so.
tl::expected<std::string, std::string> choose_token(const ListenAddress& bound, const std::string& token_file,
                                                    const std::string& token_env);

}  // namespace hilgate::web
