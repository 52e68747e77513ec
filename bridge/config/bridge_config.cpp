#include "bridge/config/bridge_config.hpp"
#include "bridge/web/web_access.hpp"

#include <cstdlib>
#include <filesystem>
#include <unistd.h>

#include "bridge/config/toml_reader.hpp"
#include "drivers/sched/cpu_list.hpp"
#include "models/sensors/sensor_model.hpp"

namespace hilgate::config {

std::string_view to_string(BusKind k) {
    switch (k) {
        case BusKind::a429: return "a429";
        case BusKind::can: return "can";
        case BusKind::modbus_server: return "modbus-server";
        case BusKind::modbus_client: return "modbus-client";
        case BusKind::gpio: return "gpio";
    }
    return "?";
}

const BusConfig* find_bus(const BridgeConfig& c, std::string_view name) {
    for (const auto& b : c.buses)
        if (b.name == name) return &b;
    return nullptr;
}

namespace {

const toml::array* array_of_tables(const toml::table& doc, std::string_view key) {
    const toml::node* node = doc.get(key);
    if (!node) return nullptr;
    if (!node->is_array_of_tables()) fail_at(*node, "'" + std::string(key) + "' must be [[" + std::string(key) + "]] tables");
    return node->as_array();
}

// A CPU list key: "2" or "2-3,5", as taskset -c writes it.
std::vector<int> cpu_list(const toml::table& t, std::string_view key) {
    const toml::node* node = t.get(key);
    if (!node) return {};
    const auto text = node->value_exact<std::string>();
    if (!text) fail_at(*node, "'" + std::string(key) + "' is a CPU list in quotes, like \"2\" or \"2-3,5\"");
    auto cpus = sched::parse_cpu_list(*text);
    if (!cpus) fail_at(*node, "'" + std::string(key) + "': " + cpus.error());
    return *cpus;
}

BenchConfig parse_bench(const toml::table& doc) {
    BenchConfig b;
    const toml::table* t = doc.get_as<toml::table>("bench");
    if (!t) return b;
    check_table_keys(*t, {"bench"});
    b.name = get<std::string>(*t, "name").value_or(b.name);
    b.speed = get<double>(*t, "speed").value_or(b.speed);
    b.duration_s = get<double>(*t, "duration_s").value_or(b.duration_s);
    b.model_rate_hz = get<double>(*t, "model_rate_hz").value_or(b.model_rate_hz);
    b.status_rate_hz = get<double>(*t, "status_rate_hz").value_or(b.status_rate_hz);
    b.latency_allowance_ms = get<double>(*t, "latency_allowance_ms").value_or(b.latency_allowance_ms);
    b.run_dir = get<std::string>(*t, "run_dir").value_or(b.run_dir);
    b.control_socket = get<std::string>(*t, "control_socket").value_or("");
    if (auto seed = get<std::int64_t>(*t, "seed")) {
        if (*seed < 0) fail_at(*t->get("seed"), "seed must be >= 0");
        b.seed = static_cast<std::uint64_t>(*seed);
    }
    b.frame_path_cpus = cpu_list(*t, "frame_path_cpus");
    b.worker_cpus = cpu_list(*t, "worker_cpus");
    if (auto p = get<std::int64_t>(*t, "frame_path_priority")) {
        if (*p < 0 || *p > 99) fail_at(*t->get("frame_path_priority"), "frame_path_priority must be 0..99 (0: normal scheduling)");
        b.frame_path_priority = static_cast<int>(*p);
    }
    if (!(b.speed > 0 && b.speed <= 1000)) fail_at(*t->get("speed"), "speed must be in (0, 1000]");
    if (b.duration_s < 0) fail_at(*t->get("duration_s"), "duration_s must be >= 0");
    if (!(b.model_rate_hz >= 1 && b.model_rate_hz <= 10000))
        fail_at(*t->get("model_rate_hz"), "model_rate_hz must be 1..10000");
    for (char c : b.name)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_'))
            fail_at(*t->get("name"), "bench name uses letters, digits, '-' and '_' (it names MQTT topics and files)");
    return b;
}

RecordConfig parse_record(const toml::table& doc) {
    RecordConfig r;
    const toml::node* node = doc.get("record");
    if (!node) return r;
    const toml::table* t = node->as_table();
    if (!t) fail_at(*node, "[record] is a table");
    check_table_keys(*t, {"record"});
    if (const toml::node* f = t->get("on_write_failure")) {
        const auto text = f->value_exact<std::string>();
        if (text && *text == "continue") r.on_write_failure = OnWriteFailure::go_on;
        else if (text && *text == "stop") r.on_write_failure = OnWriteFailure::stop;
        else fail_at(*f, "on_write_failure is \"continue\" (the run goes on, the loss counted) or \"stop\"");
    }
    return r;
}

}  // namespace

std::string_view to_string(OnWriteFailure f) { return f == OnWriteFailure::stop ? "stop" : "continue"; }

namespace {

BusConfig parse_bus(const toml::table& t) {
    BusConfig b;
    b.file = source_file(t);
    b.line = source_line(t);
    b.name = require<std::string>(t, "name", "a [[bus]] entry");
    const auto kind = require<std::string>(t, "kind", "a [[bus]] entry");
    if (kind == "a429") b.kind = BusKind::a429;
    else if (kind == "can") b.kind = BusKind::can;
    else if (kind == "modbus-server") b.kind = BusKind::modbus_server;
    else if (kind == "modbus-client") b.kind = BusKind::modbus_client;
    else if (kind == "gpio") b.kind = BusKind::gpio;
    else fail_at(*t.get("kind"), "bus kind '" + kind + "' is not a429, can, modbus-server, modbus-client or gpio");
    if (b.kind != BusKind::a429) {
        b.emulate = get<bool>(t, "emulate").value_or(false);
        b.readback = get<bool>(t, "readback").value_or(false);
        if (b.readback && b.kind != BusKind::can) fail_at(*t.get("readback"), "readback = true is for a429 and can buses");
        if (b.emulate && (b.kind == BusKind::modbus_server || b.kind == BusKind::gpio))
            fail_at(*t.get("emulate"), "emulate = true is for a429, can and modbus-client buses");
        for (const auto& [key, node] : t) {
            const auto k = key.str();
            if (k != "name" && k != "kind" && k != "emulate" && k != "readback") b.extra.insert(key, node);  // read by that bus's adapter
        }
        return b;
    }
    check_table_keys(t, {"bus", "bus.a429"}, "an a429 bus");
    b.port = get<std::string>(t, "port").value_or("");
    b.pty = get<std::string>(t, "pty").value_or("");
    b.baud = static_cast<int>(get<std::int64_t>(t, "baud").value_or(b.baud));
    b.frame = get<std::string>(t, "frame").value_or(b.frame);
    b.flow = get<std::string>(t, "flow").value_or(b.flow);
    b.framing = get<std::string>(t, "framing").value_or(b.framing);
    b.label_order = get<std::string>(t, "label_order").value_or(b.label_order);
    b.byte_order = get<std::string>(t, "byte_order").value_or(b.byte_order);
    b.labels_file = get<std::string>(t, "labels").value_or("");
    b.emulate = get<bool>(t, "emulate").value_or(false);
    b.readback = get<bool>(t, "readback").value_or(false);
    if (b.readback && (b.pty.empty() || b.emulate))
        fail_at(*t.get("readback"), "readback = true is for a virtual bus (pty = ...) that hilgate publishes on");
    if (b.kind == BusKind::a429 && b.port.empty() == b.pty.empty())
        fail_at(t, "an a429 bus needs exactly one of port = \"/dev/...\" or pty = \"link path\"");
    if (b.emulate && b.pty.empty()) fail_at(*t.get("emulate"), "emulate = true needs a virtual bus (pty = ...)");
    if (const toml::node* reopen = t.get("reopen_max_ms")) {
        const auto ms = reopen->value_exact<std::int64_t>();
        if (!ms || *ms < 10 || *ms > 600000) fail_at(*reopen, "reopen_max_ms is a whole number of milliseconds, 10..600000");
        if (b.port.empty()) fail_at(*reopen, "reopen_max_ms is for a real port (port = ...): a virtual bus is not unplugged");
        b.reopen_max_ms = static_cast<int>(*ms);
    }
    return b;
}

Binding parse_binding(const toml::node& node, std::string_view what) {
    const toml::table* t = node.as_table();
    if (!t) fail_at(node, std::string(what) + " is a table: { bus = \"...\", ... }");
    Binding b;
    b.file = source_file(node);
    b.line = source_line(node);
    b.bus = require<std::string>(*t, "bus", what);
    for (const auto& [key, value] : *t)
        if (key.str() != "bus") b.spec.insert(key, value);
    return b;
}

ParameterConfig parse_parameter(const toml::table& t) {
    check_table_keys(t, {"parameter"});
    ParameterConfig p;
    p.file = source_file(t);
    p.line = source_line(t);
    p.name = require<std::string>(t, "name", "a [[parameter]] entry");
    p.model = get<std::string>(t, "model").value_or("");
    p.model_line = t.get("model") ? source_line(*t.get("model")) : p.line;
    p.circular = get<bool>(t, "circular").value_or(false);
    if (const toml::node* s = t.get("source")) p.source = parse_binding(*s, "source");
    if (const toml::node* pub = t.get("publish")) {
        if (const toml::array* list = pub->as_array()) {
            for (const auto& e : *list) p.publish.push_back(parse_binding(e, "a publish entry"));
        } else {
            p.publish.push_back(parse_binding(*pub, "publish"));
        }
    }
    auto& v = p.validation;
    v.gate_sigma = get<double>(t, "gate_sigma").value_or(v.gate_sigma);
    v.ratio_tau_s = get<double>(t, "ratio_tau_s").value_or(v.ratio_tau_s);
    v.confirm_s = get<double>(t, "confirm_s").value_or(v.confirm_s);
    v.recover_s = get<double>(t, "recover_s").value_or(v.recover_s);
    v.stale_factor = get<double>(t, "stale_factor").value_or(v.stale_factor);
    v.frozen_samples = static_cast<int>(get<std::int64_t>(t, "frozen_samples").value_or(v.frozen_samples));
    if (!(v.gate_sigma > 0)) fail_at(*t.get("gate_sigma"), "gate_sigma must be positive");
    if (!(v.ratio_tau_s > 0)) fail_at(*t.get("ratio_tau_s"), "ratio_tau_s must be positive");
    if (!(v.stale_factor >= 1)) fail_at(*t.get("stale_factor"), "stale_factor must be >= 1");
    auto& c = p.correction;
    c.remove_bias = get<bool>(t, "remove_bias").value_or(c.remove_bias);
    c.bias_tau_s = get<double>(t, "bias_tau_s").value_or(c.bias_tau_s);
    if (auto on = get<std::string>(t, "on_failed")) {
        if (*on == "substitute") p.on_failed = OnFailed::substitute;
        else if (*on == "hold") p.on_failed = OnFailed::hold;
        else if (*on == "pass") p.on_failed = OnFailed::pass;
        else fail_at(*t.get("on_failed"), "on_failed is substitute, hold or pass");
    }
    if (auto st = get<std::string>(t, "failed_status")) {
        if (*st == "ncd") p.failed_status = FailedStatus::ncd;
        else if (*st == "failure_warning") p.failed_status = FailedStatus::failure_warning;
        else if (*st == "test") p.failed_status = FailedStatus::test;
        else if (*st == "normal") p.failed_status = FailedStatus::normal;
        else fail_at(*t.get("failed_status"), "failed_status is ncd, failure_warning, test or normal");
    }
    if (auto w = get<std::string>(t, "while_unsettled")) {
        if (*w == "pause") p.validate_while_unsettled = false;
        else if (*w == "validate") p.validate_while_unsettled = true;
        else fail_at(*t.get("while_unsettled"), "while_unsettled is pause or validate");
    }
    if (p.model.empty() && !p.source) fail_at(t, "a parameter needs a model (its reference) or a source");
    return p;
}

// The unit of "<sensor>.<output>" from a default-built model of the sensor's type ("" when unknown; the
// sensor's own section is checked where the models are built).
std::string model_unit(const toml::table& doc, std::string_view model) {
    const auto dot = model.find('.');
    const auto* sensors = doc.get_as<toml::array>("sensor");
    if (dot == std::string_view::npos || !sensors) return "";
    for (const auto& node : *sensors) {
        const auto* t = node.as_table();
        if (!t || (*t)["name"].value_or(std::string()) != model.substr(0, dot)) continue;
        try {
            const auto m = models::make_sensor((*t)["type"].value_or(std::string()), {}, 0);
            for (const auto& o : m->outputs())
                if (o.name == model.substr(dot + 1)) return o.unit;
        } catch (const std::exception&) {
            return "";
        }
    }
    return "";
}

// A TLS file the bench cannot read is a configuration error, found by `check` before anything connects.
void check_readable(const toml::table& t, std::string_view key, const std::string& path, bool directory) {
    if (path.empty()) return;
    std::error_code ec;
    const bool kind_ok =
        directory ? std::filesystem::is_directory(path, ec) : std::filesystem::is_regular_file(path, ec);
    if (kind_ok && ::access(path.c_str(), R_OK) == 0) return;
    const std::string why = !std::filesystem::exists(path, ec) ? "no such file"
                            : !kind_ok ? (directory ? "not a directory" : "not a file")
                                       : "not readable";
    fail_at(*t.get(key), std::string(key) + " '" + path + "': " + why);
}

std::optional<MqttConfig> parse_mqtt(const toml::table& doc, const BenchConfig& bench) {
    const toml::table* t = doc.get_as<toml::table>("mqtt");
    if (!t) return std::nullopt;
    check_table_keys(*t, {"mqtt"});
    MqttConfig m;
    m.file = source_file(*t);
    m.line = source_line(*t);
    m.bench = bench.name;
    m.host = get<std::string>(*t, "host").value_or(m.host);
    m.port = static_cast<int>(get<std::int64_t>(*t, "port").value_or(m.port));
    m.username = get<std::string>(*t, "username").value_or("");
    m.password = get<std::string>(*t, "password").value_or("");
    if (auto env = get<std::string>(*t, "password_env")) {
        const char* v = std::getenv(env->c_str());
        if (!v) fail_at(*t->get("password_env"), "environment variable " + *env + " is not set");
        m.password = v;
    }
    m.client_id = get<std::string>(*t, "client_id").value_or("hilgate-" + bench.name);
    m.tls_ca_file = get<std::string>(*t, "tls_ca_file").value_or("");
    m.tls_ca_dir = get<std::string>(*t, "tls_ca_dir").value_or("");
    m.tls_cert_file = get<std::string>(*t, "tls_cert_file").value_or("");
    m.tls_key_file = get<std::string>(*t, "tls_key_file").value_or("");
    m.tls_insecure = get<bool>(*t, "tls_insecure").value_or(false);
    check_readable(*t, "tls_ca_file", m.tls_ca_file, false);
    check_readable(*t, "tls_ca_dir", m.tls_ca_dir, true);
    check_readable(*t, "tls_cert_file", m.tls_cert_file, false);
    check_readable(*t, "tls_key_file", m.tls_key_file, false);
    m.topic_prefix = get<std::string>(*t, "topic_prefix").value_or(m.topic_prefix);
    m.rate_hz = get<double>(*t, "rate_hz").value_or(m.rate_hz);
    m.heartbeat_s = get<double>(*t, "heartbeat_s").value_or(m.heartbeat_s);
    m.keepalive_s = static_cast<int>(get<std::int64_t>(*t, "keepalive_s").value_or(m.keepalive_s));
    m.commands = get<bool>(*t, "commands").value_or(true);
    if (m.port < 1 || m.port > 65535) fail_at(*t->get("port"), "port is 1..65535");
    if (!(m.rate_hz > 0)) fail_at(*t->get("rate_hz"), "rate_hz must be positive");
    if (!(m.heartbeat_s > 0)) fail_at(*t->get("heartbeat_s"), "heartbeat_s must be positive");
    if (m.keepalive_s < 5) fail_at(*t->get("keepalive_s"), "keepalive_s must be >= 5");
    if (m.password.size() && m.username.empty()) fail_at(*t, "a password needs a username");
    if (m.tls_cert_file.empty() != m.tls_key_file.empty())
        fail_at(*t, "tls_cert_file and tls_key_file go together (the client certificate and its key)");
    if (m.topic_prefix.empty() || m.topic_prefix.find_first_of("#+") != std::string::npos)
        fail_at(*t->get("topic_prefix"), "topic_prefix is a topic without wildcards");
    return m;
}

std::optional<WebConfig> parse_web(const toml::table& doc) {
    const toml::table* t = doc.get_as<toml::table>("web");
    if (!t) return std::nullopt;
    check_table_keys(*t, {"web"});
    WebConfig w;
    w.file = source_file(*t);
    w.line = source_line(*t);
    w.address = get<std::string>(*t, "address").value_or(w.address);
    w.port = static_cast<int>(get<std::int64_t>(*t, "port").value_or(w.port));
    w.token_file = get<std::string>(*t, "token_file").value_or("");
    w.token_env = get<std::string>(*t, "token_env").value_or("");
    w.stream_hz = get<double>(*t, "stream_hz").value_or(w.stream_hz);
    w.history_s = get<double>(*t, "history_s").value_or(w.history_s);
    if (w.port < 0 || w.port > 65535) fail_at(*t->get("port"), "port is 1..65535 (0: any free port)");
    if (!(w.stream_hz >= 10 && w.stream_hz <= 20)) fail_at(*t->get("stream_hz"), "stream_hz is 10..20");
    if (!(w.history_s > 0 && w.history_s <= 3600)) fail_at(*t->get("history_s"), "history_s is 0..3600 s");
    if (!w.token_file.empty() && !w.token_env.empty()) fail_at(*t, "give token_file or token_env, not both");
    if (w.address == "localhost") w.address = "127.0.0.1";
    if (!web::is_ipv4_literal(w.address))
        fail_at(*t->get("address"), "address is an IPv4 literal (127.0.0.1, 0.0.0.0, ...)");
    if (!web::is_loopback(w.address) && w.token_file.empty() && w.token_env.empty() && !std::getenv("HILGATE_WEB_TOKEN"))
        fail_at(*t->get("address"), "the web console on " + w.address +
                                       " needs a token of your own: token_file or token_env (or HILGATE_WEB_TOKEN)");
    check_readable(*t, "token_file", w.token_file, false);
    if (!w.token_env.empty() && !std::getenv(w.token_env.c_str()))
        fail_at(*t->get("token_env"), "environment variable " + w.token_env + " is not set");
    return w;
}

}  // namespace

BridgeConfig parse_bridge_config(toml::table document, std::string path) {
    BridgeConfig c;
    c.path = std::move(path);
    check_table_keys(document, {"configuration"});
    c.bench = parse_bench(document);
    c.record = parse_record(document);
    c.mqtt = parse_mqtt(document, c.bench);
    c.web = parse_web(document);
    if (const toml::array* buses = array_of_tables(document, "bus")) {
        for (const auto& node : *buses) {
            BusConfig bus = parse_bus(*node.as_table());
            if (find_bus(c, bus.name)) fail_at(node, "bus '" + bus.name + "' is defined twice");
            c.buses.push_back(std::move(bus));
        }
    }
    if (const toml::array* params = array_of_tables(document, "parameter")) {
        for (const auto& node : *params) {
            ParameterConfig p = parse_parameter(*node.as_table());
            p.unit = model_unit(document, p.model);
            for (const auto& q : c.parameters)
                if (q.name == p.name) fail_at(node, "parameter '" + p.name + "' is defined twice");
            const auto check_bus = [&](const Binding& b) {
                if (!find_bus(c, b.bus)) throw ConfigError(b.file, b.line, "no [[bus]] named '" + b.bus + "'");
            };
            if (p.source) check_bus(*p.source);
            for (const auto& b : p.publish) check_bus(b);
            c.parameters.push_back(std::move(p));
        }
    }
    c.fusions = parse_fusions(document, c.parameters);
    c.stimuli = parse_stimuli(document, c.parameters);
    c.document = std::move(document);
    return c;
}

BridgeConfig load_bridge_config(const std::string& path) { return parse_bridge_config(load_with_includes(path), path); }

}  // namespace hilgate::config
