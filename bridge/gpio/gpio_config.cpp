#include "bridge/gpio/gpio_config.hpp"

#include <set>
#include <utility>

#include "bridge/config/toml_reader.hpp"

namespace hilgate::gpio {

namespace {

using config::check_table_keys;
using config::fail_at;
using config::get;
using config::require;

template <typename T>
T or_fail(const toml::node& node, Parsed<T> parsed) {
    if (!parsed) fail_at(node, parsed.error());
    return std::move(*parsed);
}

const toml::node& at(const toml::table& table, std::string_view key) {
    const toml::node* node = table.get(key);
    return node ? *node : static_cast<const toml::node&>(table);
}

LineRef read_line(const toml::table& t, std::string_view what) {
    return or_fail(at(t, "line"), parse_line_ref(require<std::string>(t, "line", what)));
}

template <typename T>
T read_named(const toml::table& t, std::string_view key, T fallback, Parsed<T> (*parse)(std::string_view)) {
    auto text = get<std::string>(t, key);
    return text ? or_fail(at(t, key), parse(*text)) : fallback;
}

std::chrono::nanoseconds read_duration(const toml::table& t, std::string_view key,
                                       std::chrono::nanoseconds fallback) {
    auto text = get<std::string>(t, key);
    return text ? or_fail(at(t, key), parse_duration(*text)) : fallback;
}

std::vector<std::string> read_names(const toml::table& t, std::string_view key) {
    return config::get_strings(t, key, "fault names");
}

std::vector<TriggerSpec> read_triggers(const toml::table& t) {
    std::vector<TriggerSpec> triggers;
    const toml::node* node = t.get("triggers");
    if (!node) return triggers;
    const toml::table* table = node->as_table();
    if (!table) fail_at(*node, "'triggers' must be a table: { name = \"rising\" | \"falling\" | \"both\" }");
    for (const auto& [name, edge_node] : *table) {
        auto edge_text = edge_node.value_exact<std::string>();
        if (!edge_text) fail_at(edge_node, "trigger '" + std::string(name.str()) + "' needs an edge name");
        const Edge edge = or_fail(edge_node, parse_edge(*edge_text));
        if (edge == Edge::none) fail_at(edge_node, "trigger '" + std::string(name.str()) + "' needs an edge");
        triggers.push_back(TriggerSpec{std::string(name.str()), edge});
    }
    return triggers;
}

InputConfig read_input(const toml::table& t) {
    constexpr std::string_view what = "a [[gpio.input]] entry";
    check_table_keys(t, {"bus.input"}, what);
    return InputConfig{require<std::string>(t, "parameter", what),
                       read_line(t, what),
                       read_named(t, "bias", Bias::as_is, parse_bias),
                       get<bool>(t, "active_low").value_or(false),
                       read_duration(t, "debounce", std::chrono::nanoseconds{0}),
                       read_triggers(t)};
}

OutputConfig read_output(const toml::table& t) {
    constexpr std::string_view what = "a [[gpio.output]] entry";
    check_table_keys(t, {"bus.output"}, what);
    const auto rest = get<std::int64_t>(t, "rest").value_or(0);
    if (rest != 0 && rest != 1) fail_at(at(t, "rest"), "'rest' must be 0 or 1");
    return OutputConfig{require<std::string>(t, "name", what),
                        read_line(t, what),
                        static_cast<int>(rest),
                        get<bool>(t, "active_low").value_or(false),
                        read_named(t, "drive", Drive::push_pull, parse_drive),
                        read_names(t, "follow_faults"),
                        get<bool>(t, "any_fault").value_or(false)};
}

PulseConfig read_pulse(const toml::table& t) {
    constexpr std::string_view what = "a [[gpio.pulse]] entry";
    check_table_keys(t, {"bus.pulse"}, what);
    PulseConfig p{require<std::string>(t, "name", what),
                  read_line(t, what),
                  require<double>(t, "rate_hz", what),
                  or_fail(at(t, "width"), parse_duration(require<std::string>(t, "width", what))),
                  get<bool>(t, "active_low").value_or(false),
                  read_names(t, "suppress_faults")};
    if (auto train = PulseTrain::make(p.rate_hz, p.width, Timestamp{0}); !train) fail_at(t, train.error());
    return p;
}

template <typename Read>
void for_each_entry(const toml::table& gpio, std::string_view key, Read read) {
    const toml::node* node = gpio.get(key);
    if (!node) return;
    const toml::array* array = node->as_array();
    if (!array)
        fail_at(*node, "'gpio." + std::string(key) + "' must be an array of tables ([[gpio." +
                           std::string(key) + "]])");
    for (const auto& element : *array) {
        const toml::table* table = element.as_table();
        if (!table) fail_at(element, "[[gpio." + std::string(key) + "]] entries must be tables");
        read(*table);
    }
}

// Names are unique per kind and a chip:line is used once, so the error is here, not a busy line at open.
void check_unique(const toml::table& at_node, std::set<std::string>& seen, const std::string& key,
                  const std::string& what) {
    if (!seen.insert(key).second) fail_at(at_node, what + " is configured twice");
}

}  // namespace

GpioConfig read_gpio_config(const toml::table& gpio) {
    check_table_keys(gpio, {"bus.gpio"});
    GpioConfig out;
    out.consumer = get<std::string>(gpio, "consumer").value_or("hilgate");
    std::set<std::string> lines, parameters, outputs;
    for_each_entry(gpio, "input", [&](const toml::table& t) {
        out.inputs.push_back(read_input(t));
        const auto& in = out.inputs.back();
        check_unique(t, parameters, in.parameter, "gpio input '" + in.parameter + "'");
        check_unique(t, lines, in.line.chip + ":" + in.line.line,
                     "line " + in.line.chip + ":" + in.line.line);
    });
    for_each_entry(gpio, "output", [&](const toml::table& t) {
        out.outputs.push_back(read_output(t));
        const auto& o = out.outputs.back();
        check_unique(t, outputs, o.name, "gpio output '" + o.name + "'");
        check_unique(t, lines, o.line.chip + ":" + o.line.line, "line " + o.line.chip + ":" + o.line.line);
    });
    for_each_entry(gpio, "pulse", [&](const toml::table& t) {
        out.pulses.push_back(read_pulse(t));
        const auto& p = out.pulses.back();
        check_unique(t, outputs, p.name, "gpio output '" + p.name + "'");
        check_unique(t, lines, p.line.chip + ":" + p.line.line, "line " + p.line.chip + ":" + p.line.line);
    });
    return out;
}

}  // namespace hilgate::gpio
