#include "bridge/campaign/campaign_config.hpp"

#include <cmath>
#include <cstdio>

#include "bridge/config/model_config.hpp"
#include "bridge/config/toml_reader.hpp"

namespace hilgate::campaign {

namespace {

using config::fail_at;
using config::get;

constexpr std::string_view kCampaignTables[] = {"campaign", "acceptance", "matrix", "search", "sut"};

std::vector<double> numbers(const toml::table& t, std::string_view key, std::string_view what) {
    const toml::node* node = t.get(key);
    if (!node) return {};
    if (node->is_number()) return {*get<double>(t, key)};
    const toml::array* list = node->as_array();
    if (!list || list->empty())
        fail_at(*node, std::string(what) + ": '" + std::string(key) + "' is a list of numbers");
    std::vector<double> out;
    for (const auto& v : *list) {
        auto d = v.value<double>();
        if (!d || !std::isfinite(*d))
            fail_at(v, std::string(what) + ": '" + std::string(key) + "' holds numbers only");
        out.push_back(*d);
    }
    return out;
}

Acceptance acceptance_of(const toml::table* t, Acceptance base) {
    if (!t) return base;
    config::check_table_keys(*t, {"acceptance"});
    if (auto v = get<double>(*t, "max_ttd_s")) {
        if (*v <= 0) fail_at(*t->get("max_ttd_s"), "max_ttd_s is > 0");
        base.max_ttd_s = *v;
    }
    if (auto v = get<std::int64_t>(*t, "false_alarms")) {
        if (*v < 0) fail_at(*t->get("false_alarms"), "false_alarms is >= 0");
        base.false_alarms = static_cast<int>(*v);
    }
    if (auto v = get<double>(*t, "p_detect")) {
        if (*v < 0 || *v > 1) fail_at(*t->get("p_detect"), "p_detect is a probability, 0..1");
        base.p_detect = *v;
    }
    return base;
}

// The [[fault]] table of a row at one magnitude and seed; parsed by the model configuration's own rules.
toml::table fault_table(const RowSpec& row, double magnitude) {
    toml::table f = row.extra;
    f.insert_or_assign("target", row.target);
    f.insert_or_assign("type", row.type);
    if (!row.magnitude_key.empty()) {
        if (row.magnitude_key == "ssm")
            f.insert_or_assign("ssm", static_cast<std::int64_t>(std::llround(magnitude)));
        else
            f.insert_or_assign(row.magnitude_key, magnitude);
    }
    f.insert_or_assign("start_s", row.start_s);
    f.insert_or_assign("end_s", row.start_s + row.for_s);
    return f;
}

// A magnitude the [[fault]] parser refuses is an error at the matrix row, not inside a generated table.
void check_fault(const CampaignConfig& c, const RowSpec& row, double magnitude) {
    toml::table doc = c.bench.document;
    doc.erase("fault");
    toml::array faults;
    faults.push_back(fault_table(row, magnitude));
    doc.insert("fault", std::move(faults));
    try {
        const auto mc = config::parse_model_config(doc, c.path);
        if (mc.faults.empty() && mc.bus_faults.empty())
            throw config::ConfigError(row.file, row.line, "no fault");
        if (!mc.faults.empty() && mc.faults[0].sensor.empty())
            throw config::ConfigError(row.file, row.line,
                                      "target '" + row.target + "' is no <sensor>.<output> of the bench");
    } catch (const config::ConfigError& e) {
        const std::string what = e.what();
        const auto cut = what.find(": ", what.find(':') + 1);
        throw config::ConfigError(row.file, row.line, cut == std::string::npos ? what : what.substr(cut + 2));
    }
}

RowSpec row_base(const toml::table& t, const Acceptance& defaults, std::string_view what) {
    RowSpec r;
    r.file = config::source_file(t);
    r.line = config::source_line(t);
    r.type = config::require<std::string>(t, "type", what);
    r.magnitude_key =
        get<std::string>(t, "magnitude_key").value_or(std::string(default_magnitude_key(r.type)));
    if (auto f = get<double>(t, "for_s")) r.for_s = *f;
    if (r.for_s <= 0) fail_at(t, std::string(what) + ": for_s is > 0");
    if (const toml::node* extra = t.get("fault")) {
        if (!extra->is_table()) fail_at(*extra, "fault = { key = value, ... }: further [[fault]] keys");
        r.extra = *extra->as_table();
    }
    r.acceptance = acceptance_of(t.get_as<toml::table>("acceptance"), defaults);
    return r;
}

void parse_matrix(CampaignConfig& c, const toml::table& t, const Acceptance& defaults) {
    constexpr std::string_view what = "a [[matrix]] entry";
    config::check_table_keys(t, {"matrix"}, what);
    const RowSpec base = row_base(t, defaults, what);
    std::vector<std::string> targets;
    if (auto one = get<std::string>(t, "target")) targets.push_back(*one);
    if (const toml::array* list = t.get_as<toml::array>("targets"))
        for (const auto& v : *list)
            targets.push_back(v.value<std::string>() ? *v.value<std::string>()
                                                     : (fail_at(v, "targets are names"), ""));
    if (targets.empty()) fail_at(t, "a [[matrix]] entry needs target or targets");
    auto magnitudes = numbers(t, "magnitudes", what);
    if (magnitudes.empty() && !base.magnitude_key.empty())
        fail_at(t, "a " + base.type + " row needs magnitudes = [...] (its " + base.magnitude_key + ")");
    if (magnitudes.empty()) magnitudes.push_back(0);
    const auto starts = numbers(t, "start_s", what);
    if (starts.empty()) fail_at(t, "a [[matrix]] entry needs start_s");
    for (const auto& target : targets)
        for (double m : magnitudes)
            for (double s : starts) {
                RowSpec r = base;
                r.target = target, r.magnitude = m, r.start_s = s;
                check_fault(c, r, m);
                c.rows.push_back(std::move(r));
            }
}

void parse_search(CampaignConfig& c, const toml::table& t, const Acceptance& defaults) {
    constexpr std::string_view what = "a [[search]] entry";
    config::check_table_keys(t, {"search"}, what);
    SearchSpec s;
    s.row = row_base(t, defaults, what);
    s.row.target = config::require<std::string>(t, "target", what);
    if (s.row.magnitude_key.empty()) fail_at(t, "a " + s.row.type + " fault has no magnitude to search");
    s.from = config::require<double>(t, "from", what);
    s.to = config::require<double>(t, "to", what);
    s.resolution = config::require<double>(t, "resolution", what);
    if (!(s.from < s.to)) fail_at(t, "a search needs from < to");
    if (s.resolution <= 0) fail_at(*t.get("resolution"), "resolution is > 0");
    s.row.start_s = config::require<double>(t, "start_s", what);
    if (auto w = get<double>(t, "within_s")) s.row.acceptance.max_ttd_s = *w;
    if (auto p = get<double>(t, "p_detect")) s.row.acceptance.p_detect = *p;
    check_fault(c, s.row, s.from);
    check_fault(c, s.row, s.to);
    c.searches.push_back(std::move(s));
}

void parse_head(CampaignConfig& c, const toml::table& head) {
    config::check_table_keys(head, {"campaign"});
    c.name = get<std::string>(head, "name").value_or("campaign");
    for (double s : numbers(head, "seeds", "[campaign]")) {
        if (s < 0 || s != std::floor(s)) fail_at(*head.get("seeds"), "seeds are whole numbers >= 0");
        c.seeds.push_back(static_cast<std::uint64_t>(s));
    }
    if (auto n = get<std::int64_t>(head, "repeats")) {
        if (!c.seeds.empty()) fail_at(*head.get("repeats"), "give seeds or repeats, not both");
        if (*n < 1) fail_at(*head.get("repeats"), "repeats is >= 1");
        for (std::int64_t i = 1; i <= *n; ++i) c.seeds.push_back(static_cast<std::uint64_t>(i));
    }
    if (c.seeds.empty()) c.seeds.push_back(c.bench.bench.seed);
    c.duration_s = get<double>(head, "duration_s").value_or(c.bench.bench.duration_s);
    if (c.duration_s <= 0) fail_at(head, "the campaign needs a duration: duration_s here or in the bench");
}

// [sut]: the SUT's output is a bench parameter read from a bus hilgate does not play itself, or an MQTT topic.
SutSpec parse_sut(const CampaignConfig& c, const toml::table& t) {
    constexpr std::string_view what = "[sut]";
    config::check_table_keys(t, {"sut"}, what);
    SutSpec s;
    s.file = config::source_file(t);
    s.line = config::source_line(t);
    const auto text = config::require<std::string>(t, "condition", what);
    auto condition = parse_sut_condition(text);
    if (!condition) fail_at(*t.get("condition"), condition.error());
    s.condition = std::move(*condition);
    if (auto w = get<double>(t, "window_s")) {
        if (*w <= 0) fail_at(*t.get("window_s"), "window_s is > 0");
        s.window_s = *w;
    }
    if (t.contains("topic") == t.contains("parameter"))
        fail_at(t, "[sut] names one of parameter (a bench parameter the SUT's bus feeds) or topic (MQTT)");
    if (auto topic = get<std::string>(t, "topic")) {
        if (topic->empty()) fail_at(*t.get("topic"), "topic is an MQTT topic");
        if (!c.bench.mqtt) fail_at(*t.get("topic"), "a SUT topic is read from the bench's broker: it needs [mqtt]");
        if (s.condition.kind != SutCondition::Kind::value)
            fail_at(*t.get("condition"), "an MQTT message has a value only: \"value > 0\", ...");
        s.topic = *topic;
        return s;
    }
    const auto name = config::require<std::string>(t, "parameter", what);
    const auto& params = c.bench.parameters;
    std::size_t i = 0;
    while (i < params.size() && params[i].name != name) ++i;
    if (i == params.size()) fail_at(*t.get("parameter"), "no [[parameter]] '" + name + "' in the bench");
    const auto& p = params[i];
    if (!p.source)
        fail_at(*t.get("parameter"), "'" + name + "' has no source: the SUT's output is read from a bus");
    const config::BusConfig* bus = config::find_bus(c.bench, p.source->bus);
    if (bus && bus->emulate)
        fail_at(*t.get("parameter"), "'" + name + "' comes from bus '" + bus->name +
                                         "', which hilgate emulates: the SUT's output comes from a bus it writes");
    s.parameter = i;
    const bool a429 = bus && bus->kind == config::BusKind::a429;
    if (s.condition.kind == SutCondition::Kind::ssm && !a429)
        fail_at(*t.get("condition"), "an SSM condition needs an ARINC-429 source; '" + name + "' comes from '" +
                                         p.source->bus + "'");
    if (s.condition.kind == SutCondition::Kind::bit && (a429 ? s.condition.bit < 1 : s.condition.bit > 31))
        fail_at(*t.get("condition"), a429 ? "ARINC-429 bits are numbered 1..32" : "raw bits are numbered 0..31");
    return s;
}

}  // namespace

std::string_view default_magnitude_key(std::string_view type) {
    if (type == "drift") return "rate_per_s";
    if (type == "delay" || type == "frame_delay") return "delay_s";
    if (type == "parity" || type == "frame_drop") return "probability";
    if (type == "ssm") return "ssm";
    if (type == "rate") return "factor";
    if (type == "stuck" || type == "dropout" || type == "intermittent") return "";
    return "value";
}

bool is_campaign_document(const toml::table& document) {
    return document.contains("campaign");
}

bool is_campaign_file(const std::string& path) {
    try {
        return is_campaign_document(toml::parse_file(path));
    } catch (const toml::parse_error&) {
        return false;
    }
}

CampaignConfig load_campaign(const std::string& path) {
    toml::table doc = config::load_with_includes(path);
    CampaignConfig c;
    c.path = path;
    const toml::table* head = doc.get_as<toml::table>("campaign");
    if (!head) throw config::ConfigError(path, 1, "a campaign file has a [campaign] table");
    toml::table campaign_tables;
    for (auto key : kCampaignTables)
        if (toml::node* n = doc.get(key))
            campaign_tables.insert(key, std::move(*n));  // a copy loses its lines
    for (auto key : kCampaignTables) doc.erase(key);
    if (!doc.contains("bench"))
        throw config::ConfigError(path, 1, "include = [\"bench.toml\"]: the run configuration");
    c.bench = config::parse_bridge_config(std::move(doc), path);
    parse_head(c, *campaign_tables.get_as<toml::table>("campaign"));
    const Acceptance defaults =
        acceptance_of(campaign_tables.get_as<toml::table>("acceptance"), Acceptance{});
    if (const toml::array* m = campaign_tables.get_as<toml::array>("matrix"))
        for (const auto& row : *m)
            row.is_table() ? parse_matrix(c, *row.as_table(), defaults)
                           : fail_at(row, "[[matrix]] entries are tables");
    if (const toml::array* s = campaign_tables.get_as<toml::array>("search"))
        for (const auto& row : *s)
            row.is_table() ? parse_search(c, *row.as_table(), defaults)
                           : fail_at(row, "[[search]] entries are tables");
    if (const toml::node* sut = campaign_tables.get("sut"))
        c.sut = sut->is_table() ? parse_sut(c, *sut->as_table()) : (fail_at(*sut, "[sut] is a table"), SutSpec{});
    if (c.rows.empty() && c.searches.empty())
        throw config::ConfigError(path, 1, "no [[matrix]] and no [[search]]");
    return c;
}

config::BridgeConfig cell_config(const CampaignConfig& c, const RowSpec& row, double magnitude,
                                 std::uint64_t seed) {
    toml::table doc = c.bench.document;
    doc.erase("fault");
    toml::array faults;
    faults.push_back(fault_table(row, magnitude));
    doc.insert("fault", std::move(faults));
    if (toml::table* bench = doc.get_as<toml::table>("bench")) {
        bench->insert_or_assign("seed", static_cast<std::int64_t>(seed));
        bench->erase("control_socket");  // no cell opens anything
    }
    return config::parse_bridge_config(std::move(doc), c.path);
}

std::string number_text(double v) {
    char text[32];
    if (std::abs(v) < 1e15 && v == std::floor(v))
        std::snprintf(text, sizeof text, "%.1f", v);
    else
        std::snprintf(text, sizeof text, "%g", v);
    return text;
}

std::string magnitude_label(const RowSpec& row, double magnitude) {
    if (row.magnitude_key.empty()) return "";
    if (row.magnitude_key == "ssm") return "ssm=" + std::to_string(std::llround(magnitude));
    return (row.magnitude_key == "rate_per_s" ? std::string("rate") : row.magnitude_key) + "=" +
           number_text(magnitude);
}

}  // namespace hilgate::campaign
