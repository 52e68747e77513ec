#include "drivers/modbus/map_toml.hpp"

#include <toml++/toml.h>
#include <set>

#include "drivers/toml_value.hpp"

namespace hilgate::modbus {

namespace {

struct Failure {
    MapError error;
};

struct Parser {
    std::string_view source;

    [[noreturn]] void fail(const toml::node& node, const std::string& message) const {
        throw Failure{{std::string(source), static_cast<int>(node.source().begin.line), message}};
    }
    template <class T>
    std::optional<T> get(const toml::table& t, std::string_view key, bool required = false) const {
        const toml::node* node = t.get(key);
        if (!node) {
            if (required) fail(t, "register needs '" + std::string(key) + "'");
            return std::nullopt;
        }
        auto value = toml_value<T>(*node);
        if (!value) fail(*node, "'" + std::string(key) + "' has the wrong type");
        return value;
    }

    void check_keys(const toml::table& t) const {
        static const std::set<std::string_view> kKnown{"name",   "table",     "address", "type", "order",
                                                       "scale",  "offset",    "unit",    "bit",  "width",
                                                       "length", "period_ms", "schedule"};
        for (const auto& [key, node] : t)
            if (!kKnown.contains(key.str())) fail(node, "unknown key '" + std::string(key.str()) + "'");
    }

    void bit_field(const toml::table& t, MapEntry& e) const {
        const auto bit = get<std::int64_t>(t, "bit").value_or(0);
        const auto width = get<std::int64_t>(t, "width").value_or(1);
        if (bit < 0 || width < 1 || bit + width > 16) fail(t, "bit field must lie inside bits 0..15");
        e.bit_offset = static_cast<std::uint8_t>(bit);
        e.bit_width = static_cast<std::uint8_t>(width);
    }

    MapEntry entry(const toml::table& t) const {
        check_keys(t);
        MapEntry e;
        e.name = *get<std::string>(t, "name", true);
        const auto table = parse_table(*get<std::string>(t, "table", true));
        if (!table) fail(*t.get("table"), "table must be coil, discrete, input or holding");
        e.table = *table;
        const auto address = *get<std::int64_t>(t, "address", true);
        if (address < 0 || address > 65535) fail(*t.get("address"), "address must be 0..65535");
        e.address = static_cast<std::uint16_t>(address);
        const auto type =
            parse_value_type(get<std::string>(t, "type").value_or(is_bit_table(e.table) ? "bool" : "u16"));
        if (!type)
            fail(*t.get("type"), "type must be bool, u16, i16, u32, i32, f32, u64, i64, f64, bits or string");
        e.type = *type;
        if (is_bit_table(e.table) != (e.type == ValueType::boolean))
            fail(t, "coil and discrete tables hold type \"bool\", registers hold the other types");
        if (const auto order = get<std::string>(t, "order")) {
            const auto parsed = parse_word_order(*order);
            if (!parsed) fail(*t.get("order"), "order must be ABCD, CDAB, BADC or DCBA");
            e.order = *parsed;
        }
        e.scale = get<double>(t, "scale").value_or(1.0);
        if (e.scale == 0.0) fail(*t.get("scale"), "scale must not be 0");
        e.offset = get<double>(t, "offset").value_or(0.0);
        e.unit = get<std::string>(t, "unit").value_or("");
        if (e.type == ValueType::bits) bit_field(t, e);
        if (e.type == ValueType::string) {
            const auto length = get<std::int64_t>(t, "length", true).value_or(0);
            if (length < 1 || length > 125) fail(t, "string length is 1..125 registers");
            e.string_registers = static_cast<std::uint16_t>(length);
        }
        const auto period = get<std::int64_t>(t, "period_ms").value_or(0);
        if (period < 0 || period > 3600000) fail(*t.get("period_ms"), "period_ms must be 0..3600000");
        e.period_ms = static_cast<std::uint32_t>(period);
        if (address + std::max<int>(register_count(e), 1) > 65536)
            fail(t, "register runs past address 65535");
        return e;
    }
};

}  // namespace

tl::expected<std::vector<MapEntry>, MapError> parse_register_map(std::string_view toml_text,
                                                                 std::string_view source) {
    toml::table root;
    try {
        root = toml::parse(toml_text, source);
    } catch (const toml::parse_error& e) {
        return tl::unexpected(MapError{std::string(source), static_cast<int>(e.source().begin.line),
                                       std::string(e.description())});
    }
    std::vector<MapEntry> map;
    const Parser parser{source};
    try {
        const toml::node* regs = root.get("register");
        if (!regs) return map;
        const toml::array* array = regs->as_array();
        if (!array) parser.fail(*regs, "'register' must be an array of tables ([[register]])");
        std::set<std::string> names;
        for (const auto& node : *array) {
            const toml::table* t = node.as_table();
            if (!t) parser.fail(node, "each register is a table");
            MapEntry e = parser.entry(*t);
            if (!names.insert(e.name).second) parser.fail(*t, "duplicate register name '" + e.name + "'");
            map.push_back(std::move(e));
        }
    } catch (const Failure& f) {
        return tl::unexpected(f.error);
    }
    return map;
}

}  // namespace hilgate::modbus
