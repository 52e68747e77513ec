#include "bridge/engine/modbus_binding.hpp"

#include <algorithm>

#include "bridge/config/toml_reader.hpp"

namespace hilgate::engine {

RegisterBinding register_binding(const config::Binding& b, std::string name, std::initializer_list<modbus::Table> tables) {
    const auto fail = [&](const std::string& m) -> void { throw config::ConfigError(b.file, b.line, m); };
    modbus::MapEntry e;
    e.name = std::move(name);
    const auto address = config::get<std::int64_t>(b.spec, "address");
    if (!address || *address < 0 || *address > 65535) fail("a modbus binding needs address = 0..65535");
    e.address = static_cast<std::uint16_t>(*address);
    const auto table = modbus::parse_table(config::get<std::string>(b.spec, "table").value_or("holding"));
    if (!table || std::find(tables.begin(), tables.end(), *table) == tables.end()) {
        std::string allowed;
        for (auto t : tables) allowed += (allowed.empty() ? "" : ", ") + std::string(modbus::to_string(t));
        fail("table is one of " + allowed + " here");
    }
    e.table = *table;
    const auto type_default = modbus::is_bit_table(e.table) ? "bool" : "f32";
    const auto type = modbus::parse_value_type(config::get<std::string>(b.spec, "type").value_or(type_default));
    if (!type || *type == modbus::ValueType::string || *type == modbus::ValueType::bits)
        fail("type is one of bool, u16, i16, u32, i32, f32, u64, i64, f64");
    e.type = *type;
    const auto order = modbus::parse_word_order(config::get<std::string>(b.spec, "order").value_or("ABCD"));
    if (!order) fail("order is ABCD, CDAB, BADC or DCBA");
    e.order = *order;
    e.scale = config::get<double>(b.spec, "scale").value_or(1.0);
    e.offset = config::get<double>(b.spec, "offset").value_or(0.0);
    e.unit = config::get<std::string>(b.spec, "unit").value_or("");
    const auto unit = units::to_si(e.unit);
    if (!unit) fail("unit '" + e.unit + "' has no SI conversion");
    return {std::move(e), *unit};
}

}  // namespace hilgate::engine
