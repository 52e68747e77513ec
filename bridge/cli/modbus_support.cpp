#include "bridge/cli/modbus_support.hpp"

#include <cmath>
#include <csignal>
#include <numbers>

#include "bridge/cli/command.hpp"

namespace hilgate::cli::modbus_tool {

namespace {
std::atomic<bool> g_stop{false};
std::atomic<bool> g_toggle{false};
extern "C" void on_stop(int) {
    g_stop = true;
}
extern "C" void on_toggle(int) {
    g_toggle = true;
}
}  // namespace

void install_stop_signals() {
    std::signal(SIGINT, on_stop);
    std::signal(SIGTERM, on_stop);
    std::signal(SIGUSR1, on_toggle);
}
bool stop_requested() {
    return g_stop.load();
}
bool take_toggle_request() {
    return g_toggle.exchange(false);
}

void fail_at(std::string_view source, const toml::node& node, const std::string& message) {
    throw UsageError(std::string(source) + ":" + std::to_string(node.source().begin.line) + ": " + message);
}

toml::table load_toml(const std::string& path) {
    try {
        return toml::parse_file(path);
    } catch (const toml::parse_error& e) {
        throw UsageError(path + ":" + std::to_string(e.source().begin.line) + ": " +
                         std::string(e.description()));
    }
}

modbus::TcpEndpoint parse_endpoint(std::string_view text, int default_port) {
    modbus::TcpEndpoint ep;
    const auto colon = text.rfind(':');
    ep.host = std::string(text.substr(0, colon));
    ep.port = default_port;
    if (colon != std::string_view::npos) {
        try {
            std::size_t used = 0;
            const std::string port(text.substr(colon + 1));
            ep.port = std::stoi(port, &used);
            if (used != port.size() || ep.port < 0 || ep.port > 65535) throw std::invalid_argument("port");
        } catch (const std::exception&) {
            throw UsageError("bad TCP endpoint '" + std::string(text) + "' (want HOST:PORT)");
        }
    }
    if (ep.host.empty()) ep.host = "127.0.0.1";
    return ep;
}

char parse_parity(std::string_view text) {
    if (text == "N" || text == "none") return 'N';
    if (text == "E" || text == "even") return 'E';
    if (text == "O" || text == "odd") return 'O';
    throw UsageError("parity must be N, E or O (none, even, odd), not '" + std::string(text) + "'");
}

modbus::SerialLine serial_from(const toml::table& t, std::string_view source) {
    modbus::SerialLine line;
    line.device = t["rtu"].value_or(std::string());
    line.baud = static_cast<int>(t["baud"].value_or(std::int64_t{19200}));
    try {
        line.parity = parse_parity(t["parity"].value_or(std::string("E")));
    } catch (const UsageError& e) {
        fail_at(source, *t.get("parity"), e.what());
    }
    line.data_bits = static_cast<int>(t["data_bits"].value_or(std::int64_t{8}));
    line.stop_bits = static_cast<int>(t["stop_bits"].value_or(std::int64_t{1}));
    line.rs485 = t["rs485"].value_or(false);
    if (line.baud <= 0) fail_at(source, t, "baud must be > 0");
    if (line.stop_bits != 1 && line.stop_bits != 2) fail_at(source, t, "stop_bits must be 1 or 2");
    if (line.data_bits < 5 || line.data_bits > 8) fail_at(source, t, "data_bits must be 5..8");
    return line;
}

double Schedule::at(double t_s) const {
    switch (kind) {
        case Kind::constant:
            return value;
        case Kind::ramp: {
            const double phase = std::fmod(t_s, period_s) / period_s;
            return from + (to - from) * phase;
        }
        case Kind::sine:
            return offset + amplitude * std::sin(2 * std::numbers::pi * t_s / period_s +
                                                 phase_deg * std::numbers::pi / 180);
    }
    return value;
}

Schedule schedule_from(const toml::node& node, std::string_view source) {
    Schedule s;
    if (auto v = node.value<double>()) {
        s.value = *v;
        return s;
    }
    const toml::table* t = node.as_table();
    if (!t) fail_at(source, node, "schedule is a number or a table {kind = constant|ramp|sine, ...}");
    const std::string kind = (*t)["kind"].value_or(std::string("constant"));
    auto number = [&](std::string_view key, double fallback) {
        const toml::node* n = t->get(key);
        if (!n) return fallback;
        const auto v = n->value<double>();
        if (!v) fail_at(source, *n, "'" + std::string(key) + "' must be a number");
        return *v;
    };
    s.period_s = number("period_s", 60);
    if (!(s.period_s > 0)) fail_at(source, node, "period_s must be > 0");
    if (kind == "constant") {
        s.value = number("value", 0);
    } else if (kind == "ramp") {
        s.kind = Schedule::Kind::ramp;
        s.from = number("from", 0);
        s.to = number("to", 1);
    } else if (kind == "sine") {
        s.kind = Schedule::Kind::sine;
        s.offset = number("offset", 0);
        s.amplitude = number("amplitude", 1);
        s.phase_deg = number("phase_deg", 0);
    } else {
        fail_at(source, node, "schedule kind must be constant, ramp or sine");
    }
    return s;
}

}  // namespace hilgate::cli::modbus_tool
