#include "bridge/web/web_console.hpp"

#include <httplib.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "drivers/sched/placement.hpp"
#include "models/faults/fault.hpp"

namespace hilgate::web {

// The page, compiled in (bridge/web/page, see bridge/CMakeLists.txt), and where Debian's libjs-dygraphs is.
struct PageFile {
    const char* path;
    const char* type;
    std::string_view text;
};
extern const PageFile kPageFiles[];
extern const std::size_t kPageFileCount;
extern const char* const kDygraphsDir;

namespace {

// Scripts, style sheets and connections from the console only. dygraphs positions its canvases with style
// attributes (style-src-attr), which cannot run script; <style> elements and other origins stay refused.
constexpr const char* kCsp =
    "default-src 'none'; script-src 'self'; style-src 'self'; style-src-elem 'self'; style-src-attr 'unsafe-inline'; "
    "img-src 'self' data:; connect-src 'self'; "
    "base-uri 'none'; form-action 'none'; frame-ancestors 'none'";
constexpr std::size_t kMaxStreamClients = 8;   // the pool keeps threads for the API beside them
constexpr std::size_t kPoolThreads = 12;
constexpr std::size_t kMaxEdges = 4096;
constexpr std::uint64_t kMaxLagFrames = 40;     // 2 s at 20 Hz behind: jump to the newest
constexpr std::uint64_t kBatchFrames = 600;     // per write while a late joiner catches up

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("web console: cannot read " + path + " (package libjs-dygraphs)");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void security_headers(httplib::Response& res) {
    res.set_header("Content-Security-Policy", kCsp);
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Referrer-Policy", "no-referrer");  // the page's address carries the token
    res.set_header("X-Frame-Options", "DENY");
    res.set_header("Cache-Control", "no-store");
}

void refuse(httplib::Response& res, int status, const std::string& why) {
    res.status = status;
    res.set_content(nlohmann::json{{"ok", false}, {"error", why}}.dump() + "\n", "application/json");
}

void sse(std::string& out, std::string_view event, std::string_view data) {
    out += "event: ";
    out += event;
    out += "\ndata: ";
    out += data;
    out += "\n\n";
}

}  // namespace

struct WebConsole::Client {
    std::uint64_t cursor = 0;
    std::uint64_t state_version = 0;
    std::size_t edges_sent = 0;
    bool caught_up = false, end_sent = false, end_pending = false;
};

WebConsole::WebConsole(const config::WebConfig& web, ListenAddress address, std::string token,
                       std::string config_json, std::vector<std::string> models, ConsoleLinks links)
    : web_(web),
      address_(std::move(address)),
      token_(std::move(token)),
      config_json_(std::move(config_json)),
      links_(std::move(links)),
      server_(std::make_unique<httplib::Server>()),
      history_(static_cast<std::size_t>(web.history_s * web.stream_hz)),
      edges_(kMaxEdges),
      models_(std::move(models)) {
    install_routes();
}

WebConsole::~WebConsole() {
    {
        // Each stream ends its chunked response itself (serve_stream returns false, the provider calls
        // done()) before the server closes the sockets: a page sees the stream end, not a cut connection
        // (ERR_INCOMPLETE_CHUNKED_ENCODING). Bounded: a client that stopped reading is not waited for long.
        std::unique_lock lock(mutex_);
        stopping_ = true;
        changed_.notify_all();
        changed_.wait_for(lock, std::chrono::seconds(1), [this] { return counters_.clients == 0; });
    }
    server_->stop();
    if (listener_.joinable()) listener_.join();
    if (producer_.joinable()) producer_.join();
}

std::string WebConsole::url() const {
    return "http://" + address_.host + ":" + std::to_string(address_.port) + "/?token=" + token_;
}

void WebConsole::start() {
    // The page's plot library, from the Debian package found at configure time: read now, so a missing
    // package stops the run at start rather than leaving a blank page.
    const std::string dir = kDygraphsDir;
    auto js = std::make_shared<std::string>(read_file(dir + "/dygraph.min.js"));
    auto css = std::make_shared<std::string>(read_file(dir + "/dygraph.min.css"));
    server_->Get("/dygraph.min.js", [js](const httplib::Request&, httplib::Response& res) {
        res.set_content(*js, "text/javascript");
    });
    server_->Get("/dygraph.min.css", [css](const httplib::Request&, httplib::Response& res) {
        res.set_content(*css, "text/css");
    });
    if (address_.port == 0) {
        address_.port = server_->bind_to_any_port(address_.host);
        if (address_.port <= 0) throw std::runtime_error("web console: cannot bind " + address_.host);
    } else if (!server_->bind_to_port(address_.host, address_.port)) {
        throw std::runtime_error("web console: cannot bind " + address_.host + ":" + std::to_string(address_.port) +
                                 " (in use?)");
    }
    // The pool's threads are started by the listener and inherit its name (hg-web) and worker CPUs.
    listener_ = std::thread([this] {
        sched::enter_worker_thread("hg-web");
        server_->listen_after_bind();
    });
    producer_ = std::thread([this] {
        sched::enter_worker_thread("hg-web");
        produce();
    });
}

void WebConsole::set_state(std::string json) {
    {
        const std::lock_guard lock(mutex_);
        state_ = std::move(json);
        ++state_version_;
    }
    changed_.notify_all();
}

void WebConsole::finish(std::string end_json) {
    std::unique_lock lock(mutex_);
    end_ = std::move(end_json);
    changed_.notify_all();
    // The run is over and the process about to exit: give the connected pages a moment to get the verdict.
    changed_.wait_for(lock, std::chrono::seconds(2), [this] { return ended_clients_ >= counters_.clients; });
}

ConsoleCounters WebConsole::counters() const {
    const std::lock_guard lock(mutex_);
    ConsoleCounters c = counters_;
    c.dropped = feed_.dropped();
    c.edges = edges_.size();
    c.edges_not_kept = edges_.not_kept();
    return c;
}

// At the stream rate: the rings drained into one decimated frame, the edges kept; the engine asked for a
// state twice a second.
void WebConsole::produce() {
    StreamDecimator decimator(models_);
    std::string frame;
    std::vector<std::string> edges;
    const auto period = std::chrono::duration<double>(1.0 / web_.stream_hz);
    auto next = std::chrono::steady_clock::now();
    auto next_state = next;
    std::uint64_t absorbed = 0;
    while (!stopping_) {
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
        {
            std::unique_lock lock(mutex_);
            changed_.wait_until(lock, next, [this] { return stopping_.load(); });
        }
        feed_.drain_edges([&](const EdgeSlot& e) { edges.push_back(edge_json(e)); });
        feed_.drain_samples([&](const SampleSlot& s) { decimator.absorb(s); });
        const bool fresh = decimator.absorbed() != absorbed;
        absorbed = decimator.absorbed();
        if (fresh) decimator.frame_json(frame);
        if (fresh || !edges.empty()) {
            const std::lock_guard lock(mutex_);
            if (fresh) history_.push(frame), ++counters_.frames;
            for (auto& e : edges) edges_.add(std::move(e));
            edges.clear();
            feed_.set_edges_not_kept(edges_.not_kept());
        }
        changed_.notify_all();
        if (const auto now = std::chrono::steady_clock::now(); now >= next_state && end_.empty()) {
            next_state = now + std::chrono::milliseconds(500);
            if (links_.request_state) links_.request_state();
        }
        if (std::chrono::steady_clock::now() > next + std::chrono::seconds(1)) next = std::chrono::steady_clock::now();
    }
}

// One write's worth for client `c`: new edges, frames from its cursor, the newest state, the end. Waits up
// to a second for something new; false ends the connection (shutdown, or the client stopped reading).
bool WebConsole::serve_stream(Client& c, const std::function<bool(const char*, std::size_t)>& write) {
    std::string out;
    {
        std::unique_lock lock(mutex_);
        changed_.wait_for(lock, std::chrono::seconds(1), [&] {
            return stopping_ || history_.next() > c.cursor || edges_.size() > c.edges_sent ||
                   state_version_ != c.state_version || (!end_.empty() && !c.end_sent);
        });
        if (stopping_) return false;
        for (; c.edges_sent < edges_.size(); ++c.edges_sent) sse(out, "edge", edges_.at(c.edges_sent));
        c.cursor = history_.resume(c.cursor, c.caught_up, kMaxLagFrames, counters_.skipped);
        const std::uint64_t until = std::min(history_.next(), c.cursor + kBatchFrames);
        for (; c.cursor < until; ++c.cursor) sse(out, "frame", history_.at(c.cursor));
        if (c.cursor == history_.next()) c.caught_up = true;
        if (state_version_ != c.state_version && !state_.empty()) {
            sse(out, "state", state_);
            c.state_version = state_version_;
        }
        if (!end_.empty() && !c.end_sent) {
            sse(out, "end", end_);
            c.end_sent = true;
            c.end_pending = true;
        }
    }
    if (out.empty()) out = ": keep-alive\n\n";
    const bool ok = write(out.data(), out.size());
    if (c.end_pending) {
        c.end_pending = false;
        {
            const std::lock_guard lock(mutex_);
            ++ended_clients_;
        }
        changed_.notify_all();
    }
    return ok;
}

void WebConsole::install_routes() {
    auto& s = *server_;
    s.new_task_queue = [] { return new httplib::ThreadPool(kPoolThreads); };
    s.set_write_timeout(2, 0);  // a client that stops reading is dropped after 2 s, alone
    s.set_payload_max_length(4096);
    s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        security_headers(res);
        const auto refused = [&](const std::string& why) {
            {
                const std::lock_guard lock(mutex_);
                ++counters_.refused;
            }
            refuse(res, 403, why);
            return httplib::Server::HandlerResponse::Handled;
        };
        if (!host_allowed(req.get_header_value("Host"), address_)) return refused("foreign Host");
        if (req.has_header("Origin") && !origin_allowed(req.get_header_value("Origin"), address_))
            return refused("foreign Origin");
        if (req.method != "GET" && req.method != "HEAD" &&
            !bearer_matches(req.get_header_value("Authorization"), token_))
            return refused("this call needs Authorization: Bearer TOKEN (the token of the console's address)");
        return httplib::Server::HandlerResponse::Unhandled;
    });
    for (std::size_t i = 0; i < kPageFileCount; ++i) {
        const PageFile& f = kPageFiles[i];
        s.Get(f.path, [f](const httplib::Request&, httplib::Response& res) {
            res.set_content(f.text.data(), f.text.size(), f.type);
        });
    }
    s.Get("/api/config", [this](const httplib::Request&, httplib::Response& res) {
        res.set_content(config_json_, "application/json");
    });
    s.Get("/api/status", [this](const httplib::Request&, httplib::Response& res) {
        const auto reply = links_.control("status");
        if (!reply) return refuse(res, 503, "the run has ended");
        res.set_content(*reply, "application/json");
    });
    const auto mutate = [this](std::string verb) {
        return [this, verb](const httplib::Request& req, httplib::Response& res) {
            std::string_view body = req.body;
            while (!body.empty() && (body.back() == '\n' || body.back() == '\r')) body.remove_suffix(1);
            if (body.find('\n') != std::string_view::npos) return refuse(res, 400, "one request line");
            const auto reply = links_.control(body.empty() ? verb : verb + " " + std::string(body));
            if (!reply) return refuse(res, 503, "the run has ended");
            const auto j = nlohmann::json::parse(*reply, nullptr, false);
            res.status = j.is_object() && j.value("ok", false) ? 200 : 400;
            res.set_content(*reply, "application/json");
        };
    };
    s.Post("/api/inject", mutate("inject"));
    s.Post("/api/clear", mutate("clear"));
    s.Get("/api/stream", [this](const httplib::Request&, httplib::Response& res) {
        {
            const std::lock_guard lock(mutex_);
            if (counters_.clients >= kMaxStreamClients) return refuse(res, 503, "too many stream clients");
            ++counters_.clients;
            ++counters_.clients_total;
        }
        auto client = std::make_shared<Client>();
        res.set_header("X-Accel-Buffering", "no");
        res.set_chunked_content_provider(
            "text/event-stream",
            [this, client](std::size_t, httplib::DataSink& sink) {
                if (!serve_stream(*client, sink.write)) {
                    sink.done();
                    return false;
                }
                return true;
            },
            [this, client](bool) {
                {
                    const std::lock_guard lock(mutex_);
                    --counters_.clients;
                    if (client->end_sent && ended_clients_) --ended_clients_;
                }
                changed_.notify_all();
            });
    });
}

std::string console_config_json(const config::BridgeConfig& config, const config::WebConfig& web) {
    using Json = nlohmann::ordered_json;
    const auto binding = [](const config::Binding& b) {
        std::string text = b.bus;
        for (const auto& [key, value] : b.spec) {
            if (key.str() == "bus") continue;
            std::string v = "?";
            if (const auto* str = value.as_string()) v = str->get();
            else if (const auto i = value.value_exact<std::int64_t>()) v = std::to_string(*i);
            else if (const auto d = value.value_exact<double>()) v = nlohmann::json(*d).dump();
            else if (const auto b = value.value_exact<bool>()) v = *b ? "true" : "false";
            text += " " + std::string(key.str()) + "=" + v;
        }
        return text;
    };
    Json params = Json::array();
    for (const auto& p : config.parameters) {
        Json publish = Json::array();
        for (const auto& b : p.publish) publish.push_back(binding(b));
        params.push_back({{"name", p.name},
                          {"unit", p.unit},
                          {"model", p.model},
                          {"k", p.validation.gate_sigma},
                          {"source", p.source ? Json(binding(*p.source)) : Json(nullptr)},
                          {"publish", publish}});
    }
    Json reasons = Json::array();
    for (int bit = 0; bit < 16; ++bit) reasons.push_back(validate::reasons_text(static_cast<std::uint16_t>(1u << bit)));
    Json types = Json::array();
    for (const auto t : models::fault_type_names()) types.push_back(t);
    return Json{{"bench", config.bench.name},     {"stream_hz", web.stream_hz}, {"history_s", web.history_s},
                {"parameters", params},           {"reasons", reasons},         {"fault_types", types}}
        .dump();
}

}  // namespace hilgate::web
