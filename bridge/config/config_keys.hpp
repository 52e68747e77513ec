#pragma once
// Every table and key a configuration file may hold, with its type, default, unit and meaning. The parsers
// check keys against these lists (check_keys takes a table id, not a list), `hilgate help config` prints them
// and a test holds docs/configuration.md to them: a new key or table is added here, or it is not accepted.
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hilgate::config {

struct KeyDoc {
    std::string_view key;
    std::string_view type;  // string, integer, number, bool, CPU list, [strings], table, [[tables]] ...
    std::string_view default_value;  // "required", "-" (none: the key is optional and off), or the value
    std::string_view unit;           // "" when the value has none
    std::string_view meaning;        // one line
};

struct TableDoc {
    std::string_view id;  // what `hilgate help config ID` takes: "bench", "bus.a429", "binding.can.source"
    std::string_view heading;  // as written in a file: "[bench]", "[[bus]] kind = \"a429\""
    std::string_view what;     // the table in error messages: "[bench]", "an a429 bus"
    std::string_view summary;  // one line
    std::span<const KeyDoc> keys;
};

// The static tables, then one table per sensor type ("sensor.air_data" ...) built from the models' own
// parameter lists.
std::span<const TableDoc> config_tables();
// The table with this id; an unknown id is a programming error (std::logic_error).
const TableDoc& config_table(std::string_view id);
const TableDoc* find_config_table(std::string_view id);
std::vector<std::string_view> key_names(const TableDoc& table);

// `hilgate help config [TABLE]`: every table (ids and headings), or one table's keys; `markdown` gives the
// rows of docs/configuration.md.
std::string config_reference(std::string_view id, bool markdown);

}  // namespace hilgate::config
