#include "bridge/config/stimulus_config.hpp"

#include <filesystem>

#include "bridge/config/bridge_config.hpp"
#include "bridge/config/toml_reader.hpp"
#include "models/truth/bench_truth.hpp"
#include "models/truth/truth_state.hpp"

namespace hilgate::config {

namespace {

std::string_view truth_unit(std::string_view name) {
    for (const auto& q : models::truth_quantities())
        if (q.name == name) return q.unit;
    return {};
}

StimulusQuantityConfig parse_quantity(const StimulusConfig& s, const std::string& name, const toml::table& t,
                                      const std::vector<ParameterConfig>& parameters) {
    check_table_keys(t, {"stimulus.quantity"});
    const auto* q = s.profile.find(name);
    if (!q) {
        std::string known;
        for (const auto& k : s.profile.quantities) known += " " + k.name;
        fail_at(t, "profile '" + s.profile.name + "' has no quantity '" + name + "' (it has:" + known + ")");
    }
    StimulusQuantityConfig c;
    c.profile_index = static_cast<std::size_t>(q - s.profile.quantities.data());
    c.setpoint = get<std::string>(t, "setpoint").value_or("truth." + q->truth);
    if (!c.setpoint.starts_with("truth.")) fail_at(*t.get("setpoint"), "setpoint is a truth quantity: \"truth.<name>\"");
    c.setpoint = c.setpoint.substr(6);
    const auto unit = truth_unit(c.setpoint);
    if (unit.empty()) fail_at(t.get("setpoint") ? *t.get("setpoint") : t, "no truth quantity '" + c.setpoint + "'");
    // The truth's unit must be what the device unit converts to (m for ft, m/s for kt, deg for deg).
    const std::string_view si = q->to_si.si_unit;
    if (unit != si)
        fail_at(t.get("setpoint") ? *t.get("setpoint") : t,
                "truth." + c.setpoint + " is in " + std::string(unit) + ", quantity '" + name + "' takes " +
                    q->unit + " (" + std::string(si) + ")");
    c.rate = get<double>(t, "rate").value_or(q->rate.empty() ? 0.0 : q->max_rate);
    if (c.rate < 0 || (q->max_rate > 0 && c.rate > q->max_rate))
        fail_at(*t.get("rate"), "rate must be 0.." + std::to_string(q->max_rate) + " " + q->rate_unit);
    c.settle.tolerance = get<double>(t, "tolerance").value_or(q->tolerance);
    c.settle.dwell_s = get<double>(t, "dwell_s").value_or(1.0);
    c.settle.max_wait_s = get<double>(t, "max_wait_s").value_or(30.0);
    if (c.settle.tolerance <= 0 && !q->settled_mask && !q->measure_flag)
        fail_at(t, "quantity '" + name + "' needs a tolerance: the profile gives no at-set-point flag");
    if (c.settle.dwell_s < 0 || c.settle.max_wait_s <= 0) fail_at(t, "dwell_s >= 0 and max_wait_s > 0");
    // A readback replaces its truth quantity where the bench truth can take it; elsewhere (a table's rate) it
    // only gates the parameters it feeds.
    models::BenchQuantity settable{};
    const bool can_be_truth = models::parse_bench_quantity(c.setpoint, settable);
    c.readback_is_truth = get<bool>(t, "truth").value_or(can_be_truth);
    if (c.readback_is_truth && !can_be_truth)
        fail_at(*t.get("truth"), "truth." + c.setpoint + " cannot be taken from a readback (the bench truth takes " +
                                     std::string(models::bench_quantities_text()) + "): truth = false");
    if (const toml::node* f = t.get("feeds")) {
        const toml::array* list = f->as_array();
        if (!list) fail_at(*f, "feeds is a list of parameter names");
        for (const auto& e : *list) {
            const auto p = e.value<std::string>();
            std::size_t i = 0;
            while (p && i < parameters.size() && parameters[i].name != *p) ++i;
            if (!p || i == parameters.size()) fail_at(e, "feeds: no [[parameter]] named '" + p.value_or("?") + "'");
            c.feeds.push_back(i);
        }
    }
    return c;
}

StimulusConfig parse_one(const toml::table& t, const std::vector<ParameterConfig>& parameters) {
    check_table_keys(t, {"stimulus"});
    StimulusConfig s;
    s.file = source_file(t);
    s.line = source_line(t);
    s.name = require<std::string>(t, "name", "a [[stimulus]] entry");
    auto profile = require<std::string>(t, "profile", "a [[stimulus]] entry");
    const int profile_line = source_line(*t.get("profile"));
    if (profile.find('/') != std::string::npos && !std::filesystem::path(profile).is_absolute())
        profile = (std::filesystem::path(s.file).parent_path() / profile).string();
    s.profile = stimulus::load_profile(profile, s.file, profile_line);
    const auto tcp = get<std::string>(t, "tcp");
    const auto serial = get<std::string>(t, "serial");
    if (tcp.has_value() == serial.has_value())
        fail_at(t, "a [[stimulus]] needs tcp = \"HOST[:PORT]\" or serial = \"/dev/...\", not both");
    if (tcp) {
        const auto colon = tcp->rfind(':');
        s.host = tcp->substr(0, colon);
        s.port = s.profile.default_port;
        if (colon != std::string::npos) {
            try {
                s.port = std::stoi(tcp->substr(colon + 1));
            } catch (const std::exception&) {
                fail_at(*t.get("tcp"), "tcp is \"HOST:PORT\"");
            }
        }
        if (s.host.empty() || s.port < 1 || s.port > 65535) fail_at(*t.get("tcp"), "tcp is \"HOST:PORT\", port 1..65535");
    } else {
        s.serial = *serial;
        s.baud = static_cast<int>(get<std::int64_t>(t, "baud").value_or(s.baud));
        s.frame = get<std::string>(t, "frame").value_or(s.frame);
    }
    if (const toml::node* slave = t.get("slave")) {
        if (s.profile.transport != stimulus::Transport::modbus)
            fail_at(*slave, "slave is for Modbus profiles; '" + s.profile.name + "' speaks SCPI");
        s.slave = static_cast<int>(get<std::int64_t>(t, "slave").value_or(0));
        if (s.slave < 1 || s.slave > 247) fail_at(*slave, "slave is a Modbus unit id, 1..247");
    }
    if (s.profile.transport == stimulus::Transport::modbus && !s.serial.empty() && !t.get("frame"))
        s.frame = "8E1";  // Modbus RTU's default
    s.rate_hz = get<double>(t, "rate_hz").value_or(s.rate_hz);
    if (!(s.rate_hz > 0 && s.rate_hz <= 1000)) fail_at(*t.get("rate_hz"), "rate_hz is 0..1000 set-points per second");
    s.reconnect_max_s = get<double>(t, "reconnect_max_s").value_or(s.reconnect_max_s);
    if (!(s.reconnect_max_s >= 0.25)) fail_at(*t.get("reconnect_max_s"), "reconnect_max_s must be >= 0.25");
    s.verify = get<bool>(t, "verify").value_or(true);
    const toml::node* qs = t.get("quantity");
    if (!qs || !qs->is_table())
        fail_at(t, "a [[stimulus]] names what it commands: [stimulus.quantity.<name>] per profile quantity");
    for (const auto& [key, node] : *qs->as_table()) {
        if (!node.is_table()) fail_at(node, "stimulus.quantity." + std::string(key.str()) + " is a table");
        s.quantities.push_back(parse_quantity(s, std::string(key.str()), *node.as_table(), parameters));
    }
    if (s.quantities.empty()) fail_at(*qs, "a [[stimulus]] commands at least one quantity");
    return s;
}

}  // namespace

std::vector<StimulusConfig> parse_stimuli(const toml::table& document, const std::vector<ParameterConfig>& parameters) {
    std::vector<StimulusConfig> out;
    const toml::node* node = document.get("stimulus");
    if (!node) return out;
    if (!node->is_array_of_tables()) fail_at(*node, "stimulus devices are [[stimulus]] tables");
    for (const auto& t : *node->as_array()) {
        out.push_back(parse_one(*t.as_table(), parameters));
        for (std::size_t i = 0; i + 1 < out.size(); ++i)
            if (out[i].name == out.back().name) fail_at(t, "stimulus '" + out.back().name + "' is defined twice");
        for (const auto& q : out.back().quantities)
            for (std::size_t i = 0; i + 1 < out.size(); ++i)
                for (const auto& other : out[i].quantities)
                    if (q.readback_is_truth && other.readback_is_truth && q.setpoint == other.setpoint)
                        fail_at(t, "truth." + q.setpoint + " is read back from two stimulus devices");
    }
    return out;
}

}  // namespace hilgate::config
