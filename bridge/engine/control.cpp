#include "bridge/engine/control.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "bridge/config/model_config.hpp"
#include "bridge/engine/engine.hpp"
#include "bridge/engine/status_view.hpp"

namespace hilgate::engine {

namespace {

using Json = nlohmann::ordered_json;

Json error(const std::string& message) { return Json{{"ok", false}, {"error", message}}; }

// "target=adc.cas_mps type=bias value=5 for_s=30" -> a [[fault]] table, times made absolute from now.
Json inject(Engine& e, std::string_view args) {
    std::string toml_text = "[[fault]]\n";
    double start = 0, duration = -1;
    while (!args.empty()) {
        const auto space = args.find(' ');
        std::string_view pair = args.substr(0, space);
        args = space == std::string_view::npos ? std::string_view{} : args.substr(space + 1);
        if (pair.empty()) continue;
        const auto eq = pair.find('=');
        if (eq == std::string_view::npos || eq == 0) return error("expected KEY=VALUE, got '" + std::string(pair) + "'");
        const std::string key(pair.substr(0, eq));
        const std::string value(pair.substr(eq + 1));
        double number = 0;
        const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), number);
        const bool numeric = ec == std::errc{} && end == value.data() + value.size();
        if (key == "start_s" || key == "for_s") {
            if (!numeric) return error(key + " is a number of seconds");
            (key == "start_s" ? start : duration) = number;
            continue;
        }
        if (key == "end_s") return error("use for_s (seconds from the start) at run time");
        for (char c : key)
            if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return error("bad key '" + key + "'");
        toml_text += key + " = " + (numeric || value == "true" || value == "false" ? value : Json(value).dump()) + "\n";
    }
    toml_text += "start_s = " + std::to_string(e.now_s() + start) + "\n";
    if (duration >= 0) toml_text += "end_s = " + std::to_string(e.now_s() + start + duration) + "\n";
    try {
        const auto faults = config::parse_model_config(toml::parse(toml_text, std::string_view("<hilgate ctl>")), "<hilgate ctl>");
        e.campaign_for_control().inject(faults);
        return Json{{"ok", true}, {"injected", faults.faults.size() + faults.bus_faults.size()}, {"t_s", e.now_s()}};
    } catch (const config::ConfigError& err) {
        return error(err.what());
    } catch (const toml::parse_error& err) {
        return error(std::string(err.description()));
    }
}

}  // namespace

Json status_json(const Engine& e, bool parameters) {
    Json reply{{"ok", true}, {"t_s", e.now_s()}};
    Json params = Json::array();
    for (const auto& c : e.channels()) {
        if (!parameters) break;
        const auto& v = c.validator();
        params.push_back({{"name", c.config().name},
                          {"health", validate::to_string(v.health())},
                          {"reasons", validate::reasons_text(v.reasons())},
                          {"measured", c.last_measured()},
                          {"reference", c.last_expected()},
                          {"residual", v.residual()},
                          {"sigma", c.last_sigma()},
                          {"ratio", v.filtered_ratio()},
                          {"bias", c.bias().bias()},
                          {"samples", v.counters().samples},
                          {"substituted", c.substituted()},
                          {"fused", c.fused()}});
    }
    Json buses = Json::array();
    std::vector<NamedCounter> counters;
    for (const auto& p : e.ports()) {
        counters.clear();
        p->counters(counters);
        Json bus{{"name", p->config().name}, {"kind", config::to_string(p->config().kind)}};
        for (const auto& c : counters) bus[std::string(c.name)] = c.value;
        buses.push_back(std::move(bus));
    }
    Json stimuli = Json::array();
    for (const auto& d : e.stimuli().devices()) {
        Json device{{"name", d.config->name}, {"profile", d.config->profile.name},
                    {"state", stimulus::to_string(d.state)}, {"why", d.why}};
        Json quantities = Json::array();
        for (std::size_t i = 0; i < d.quantities.size(); ++i) {
            const auto& q = d.quantities[i];
            const auto& pq = d.config->profile.quantities[d.config->quantities[i].profile_index];
            quantities.push_back({{"name", pq.name}, {"truth", d.config->quantities[i].setpoint},
                                  {"commanded_si", q.commanded_si}, {"actual_si", q.actual_si},
                                  {"settle", stimulus::to_string(q.settle)}, {"readbacks", q.readbacks},
                                  {"not_settled_faults", q.timeouts}});
        }
        device["quantities"] = std::move(quantities);
        if (d.worker)
            for (const auto& c : stimulus::named_counters(d.worker->counters())) device[std::string(c.name)] = c.value;
        stimuli.push_back(std::move(device));
    }
    if (parameters) reply["parameters"] = std::move(params);
    reply["buses"] = std::move(buses);
    reply["stimuli"] = std::move(stimuli);
    for (const RunObserver* o : e.observers()) {
        ObserverStatus s;
        if (!o->status(s)) continue;
        Json part{{"state", s.state}};
        if (!s.error.empty()) part["error"] = s.error;
        for (const auto& [name, text] : s.texts) part[std::string(name)] = text;
        for (const auto& [name, value] : s.values) part[std::string(name)] = value;
        for (const auto& [name, value] : s.counters) part[std::string(name)] = value;
        reply[s.name] = std::move(part);
    }
    return reply;
}

Json faults_json(const Engine& e) {
    Json faults = Json::array();
    for (const auto& w : e.campaign().windows())
        faults.push_back({{"name", w.name},
                          {"target", w.target},
                          {"type", w.type},
                          {"start_s", w.start_s},
                          {"end_s", std::isinf(w.end_s) ? Json(nullptr) : Json(w.end_s)},
                          {"active", e.now_s() >= w.start_s && e.now_s() < w.end_s}});
    return faults;
}

std::string handle_control(Engine& e, std::string_view request) {
    while (!request.empty() && (request.back() == '\n' || request.back() == '\r')) request.remove_suffix(1);
    const auto space = request.find(' ');
    const std::string_view verb = request.substr(0, space);
    const std::string_view rest = space == std::string_view::npos ? std::string_view{} : request.substr(space + 1);
    Json reply;
    if (verb == "status") {
        reply = status_json(e);
    } else if (verb == "list") {
        reply = Json{{"ok", true}, {"t_s", e.now_s()}, {"faults", faults_json(e)}};
    } else if (verb == "inject") {
        reply = inject(e, rest);
    } else if (verb == "clear") {
        reply = Json{{"ok", true}, {"cleared", e.campaign_for_control().clear_injected(e.now_s())}};
    } else if (verb == "snapshot") {
        reply = Json{{"ok", true}, {"text", status_table(e)}};
    } else {
        reply = error("unknown request '" + std::string(verb) + "' (status, list, inject, clear, snapshot)");
    }
    return reply.dump() + "\n";
}

ControlServer::ControlServer(const std::string& path, Engine& engine, EventLoop& loop)
    : path_(path), engine_(engine), loop_(loop) {
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path.size() >= sizeof addr.sun_path) throw std::runtime_error("control socket path too long: " + path);
    std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
    listen_fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (listen_fd_ < 0) throw std::runtime_error("control socket: " + std::string(std::strerror(errno)));
    unlink(path.c_str());  // a socket left by a run that crashed
    if (bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || listen(listen_fd_, 8) != 0) {
        const std::string why = std::strerror(errno);
        close(listen_fd_);
        throw std::runtime_error("control socket " + path + ": " + why);
    }
    chmod(path.c_str(), 0660);
    loop_.add(listen_fd_, EPOLLIN, [this](std::uint32_t) { accept_client(); });
}

ControlServer::~ControlServer() {
    if (listen_fd_ >= 0) {
        loop_.remove(listen_fd_);
        close(listen_fd_);
        unlink(path_.c_str());
    }
}

void ControlServer::accept_client() {
    const int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) return;
    // One short request per connection; a client that sends nothing within 100 ms is dropped.
    timeval timeout{0, 100'000};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    char buffer[1024];
    std::string request;
    while (request.find('\n') == std::string::npos && request.size() < 4096) {
        const ssize_t n = read(fd, buffer, sizeof buffer);
        if (n <= 0) break;
        request.append(buffer, static_cast<std::size_t>(n));
    }
    if (!request.empty()) {
        const std::string reply = handle_control(engine_, request.substr(0, request.find('\n')));
        [[maybe_unused]] const auto written = write(fd, reply.data(), reply.size());
    }
    close(fd);
}

}  // namespace hilgate::engine
