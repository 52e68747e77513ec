#include "bridge/web/web_access.hpp"

#include <sys/random.h>

#include <charconv>
#include <cstdlib>
#include <fstream>

namespace hilgate::web {

namespace {

bool parse_port(std::string_view text, int& port) {
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), port);
    return ec == std::errc{} && end == text.data() + text.size() && !text.empty() && port >= 0 && port <= 65535;
}

// "HOST:PORT" -> its parts; false without a port.
bool split_host_port(std::string_view text, std::string_view& host, int& port) {
    const auto colon = text.rfind(':');
    if (colon == std::string_view::npos) return false;
    host = text.substr(0, colon);
    return parse_port(text.substr(colon + 1), port);
}

}  // namespace

bool is_ipv4_literal(std::string_view host) {
    int parts = 0;
    while (parts < 4) {
        const auto dot = host.find('.');
        const auto part = host.substr(0, dot);
        int v = -1;
        const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
        if (ec != std::errc{} || end != part.data() + part.size() || part.empty() || part.size() > 3 || v > 255)
            return false;
        ++parts;
        if (dot == std::string_view::npos) break;
        host.remove_prefix(dot + 1);
    }
    return parts == 4 && host.find('.') == std::string_view::npos;
}

bool is_loopback(std::string_view host) { return is_ipv4_literal(host) && host.starts_with("127."); }

tl::expected<ListenAddress, std::string> parse_listen_address(std::string_view text) {
    ListenAddress a;
    std::string_view host = "127.0.0.1";
    int port = 0;
    if (text.find(':') == std::string_view::npos) {
        if (!parse_port(text, port)) return tl::unexpected("expected [ADDR:]PORT, got '" + std::string(text) + "'");
    } else if (!split_host_port(text, host, port)) {
        return tl::unexpected("expected [ADDR:]PORT with PORT 0..65535, got '" + std::string(text) + "'");
    }
    if (host == "localhost") host = "127.0.0.1";
    if (!is_ipv4_literal(host))
        return tl::unexpected("the address is an IPv4 literal (127.0.0.1, 0.0.0.0, ...), got '" + std::string(host) + "'");
    a.host = std::string(host);
    a.port = port;
    return a;
}

bool host_allowed(std::string_view host_header, const ListenAddress& bound) {
    std::string_view host;
    int port = -1;
    if (!split_host_port(host_header, host, port) || port != bound.port) return false;
    if (is_loopback(bound.host)) return host == bound.host || host == "localhost" || host == "127.0.0.1";
    if (bound.host == "0.0.0.0") return is_ipv4_literal(host);
    return host == bound.host;
}

bool origin_allowed(std::string_view origin_header, const ListenAddress& bound) {
    constexpr std::string_view scheme = "http://";
    if (!origin_header.starts_with(scheme)) return false;
    return host_allowed(origin_header.substr(scheme.size()), bound);
}

bool bearer_matches(std::string_view authorization_header, std::string_view token) {
    constexpr std::string_view prefix = "Bearer ";
    if (token.empty() || !authorization_header.starts_with(prefix)) return false;
    const auto given = authorization_header.substr(prefix.size());
    if (given.size() != token.size()) return false;
    unsigned char diff = 0;
    for (std::size_t i = 0; i < token.size(); ++i)
        diff |= static_cast<unsigned char>(given[i] ^ token[i]);
    return diff == 0;
}

std::string random_token() {
    unsigned char bytes[16];
    std::size_t have = 0;
    while (have < sizeof bytes) {
        const ssize_t n = getrandom(bytes + have, sizeof bytes - have, 0);
        if (n > 0) have += static_cast<std::size_t>(n);
    }
    static constexpr char hex[] = "0123456789abcdef";
    std::string token;
    for (unsigned char b : bytes) token += hex[b >> 4], token += hex[b & 15];
    return token;
}

tl::expected<std::string, std::string> choose_token(const ListenAddress& bound, const std::string& token_file,
                                                    const std::string& token_env) {
    std::string token;
    if (!token_file.empty()) {
        std::ifstream in(token_file);
        if (!in || !std::getline(in, token)) return tl::unexpected("cannot read the token file " + token_file);
    } else if (!token_env.empty()) {
        const char* v = std::getenv(token_env.c_str());
        if (!v) return tl::unexpected("environment variable " + token_env + " is not set");
        token = v;
    } else {
        if (!is_loopback(bound.host))
            return tl::unexpected("the web console on " + bound.host +
                                  " needs a token of your own: [web] token_file or token_env (or HILGATE_WEB_TOKEN)");
        return random_token();
    }
    while (!token.empty() && (token.back() == '\r' || token.back() == ' ')) token.pop_back();
    if (token.size() < 16) return tl::unexpected(std::string("the web token must be at least 16 characters"));
    for (char c : token)
        if (c <= ' ' || c > '~') return tl::unexpected(std::string("the web token is printable ASCII without spaces"));
    return token;
}

}  // namespace hilgate::web
