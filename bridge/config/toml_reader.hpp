#pragma once
// Reading TOML into plain structs with `file:line` errors: every lookup names the node it failed on.
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <toml++/toml.h>
#include <vector>

#include "bridge/config/config_error.hpp"
#include "drivers/toml_value.hpp"

namespace hilgate::config {

[[noreturn]] void fail_at(const toml::node& node, const std::string& message);
std::string source_file(const toml::node& node);
int source_line(const toml::node& node);

// Every key of `table` must be a key of one of the configuration tables `ids` (bridge/config/config_keys.cpp,
// the one list `hilgate help config` and docs/configuration.md are held to). `what` names the table in the
// message (default: the first table's); one starting with "for " reads "unknown key 'k' for ...".
void check_table_keys(const toml::table& table, std::initializer_list<std::string_view> ids,
                      std::string_view what = {});
// Data files that are not a bench configuration (stimulus profiles) are checked against their own lists.
void check_keys_in_list(const toml::table& table, std::span<const std::string_view> allowed, std::string_view what);

template <class T>
std::optional<T> get(const toml::table& table, std::string_view key) {
    const toml::node* node = table.get(key);
    if (!node) return std::nullopt;
    auto value = toml_value<T>(*node);
    if (!value) fail_at(*node, "'" + std::string(key) + "' has the wrong type");
    return value;
}

// The list of strings at `key` (empty when absent); `what` names its items in the error ("fault names").
std::vector<std::string> get_strings(const toml::table& table, std::string_view key, std::string_view what);

template <class T>
T require(const toml::table& table, std::string_view key, std::string_view what) {
    auto value = get<T>(table, key);
    if (!value) fail_at(table, std::string(what) + " needs '" + std::string(key) + "'");
    return *value;
}

// Parses a file and its `include = ["a.toml", ...]` (relative to the including file): arrays of tables are
// appended, tables merged; a key defined twice is an error naming both places.
toml::table load_with_includes(const std::string& path);

}  // namespace hilgate::config
