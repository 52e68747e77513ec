#include "bridge/config/toml_reader.hpp"

#include <filesystem>

#include "bridge/config/config_keys.hpp"

namespace hilgate::config {

std::string source_file(const toml::node& node) {
    const auto& path = node.source().path;
    return path ? *path : std::string("<config>");
}

int source_line(const toml::node& node) { return static_cast<int>(node.source().begin.line); }

void fail_at(const toml::node& node, const std::string& message) {
    throw ConfigError(source_file(node), source_line(node), message);
}

void check_keys_in_list(const toml::table& table, std::span<const std::string_view> allowed, std::string_view what) {
    for (const auto& [key, node] : table) {
        bool known = false;
        for (auto a : allowed) known |= key.str() == a;
        if (known) continue;
        std::string list;
        for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        const std::string where = what.starts_with("for ") ? std::string(what) : "in " + std::string(what);
        fail_at(node, "unknown key '" + std::string(key.str()) + "' " + where + " (known: " + list + ")");
    }
}

void check_table_keys(const toml::table& table, std::initializer_list<std::string_view> ids, std::string_view what) {
    std::vector<std::string_view> allowed;
    for (auto id : ids)
        for (auto k : key_names(config_table(id))) allowed.push_back(k);
    check_keys_in_list(table, allowed, what.empty() ? config_table(*ids.begin()).what : what);
}

std::vector<std::string> get_strings(const toml::table& table, std::string_view key, std::string_view what) {
    std::vector<std::string> out;
    const toml::node* node = table.get(key);
    if (!node) return out;
    const toml::array* array = node->as_array();
    if (!array) fail_at(*node, "'" + std::string(key) + "' must be a list of " + std::string(what));
    for (const auto& element : *array) {
        auto text = element.value_exact<std::string>();
        if (!text) fail_at(element, "'" + std::string(key) + "' must hold strings");
        out.push_back(*text);
    }
    return out;
}

namespace {

void merge(toml::table& into, toml::table&& from) {
    for (auto&& [key, node] : from) {
        toml::node* existing = into.get(key);
        if (!existing) {
            into.insert(key, std::move(node));
        } else if (existing->is_array_of_tables() && node.is_array_of_tables()) {
            for (auto&& element : *node.as_array()) existing->as_array()->push_back(std::move(element));
        } else if (existing->is_table() && node.is_table()) {
            merge(*existing->as_table(), std::move(*node.as_table()));
        } else {
            fail_at(node, "'" + std::string(key.str()) + "' is already defined at " + source_file(*existing) + ":" +
                              std::to_string(source_line(*existing)));
        }
    }
}

// A file's paths are relative to that file: made whole as it is read, so a document merged from includes,
// copied (a campaign's cells) or stored (a record) still finds them. Bus label databases and DBCs, the CSV flight.
void anchor_paths(toml::table& doc, const std::filesystem::path& base) {
    const auto anchor = [&](toml::table& t, std::string_view key) {
        if (auto* v = t.get_as<std::string>(key); v && !v->get().empty() && std::filesystem::path(v->get()).is_relative())
            *v = (base / v->get()).string();
    };
    if (auto* buses = doc.get_as<toml::array>("bus"))
        for (auto& b : *buses)
            if (auto* t = b.as_table()) anchor(*t, "labels"), anchor(*t, "dbc");
    if (auto* truth = doc.get_as<toml::table>("truth")) anchor(*truth, "file");
}

toml::table load(const std::string& path, int depth) {
    if (depth > 8) throw ConfigError(path, 1, "includes nested more than 8 deep (a cycle?)");
    toml::table doc;
    try {
        doc = toml::parse_file(path);
    } catch (const toml::parse_error& e) {
        const bool missing = !std::filesystem::exists(path);
        throw ConfigError(path, static_cast<int>(e.source().begin.line),
                          missing ? "cannot open the file" : std::string(e.description()));
    }
    anchor_paths(doc, std::filesystem::path(path).parent_path());
    toml::node_view includes = doc["include"];
    if (!includes) return doc;
    const toml::array* list = includes.as_array();
    if (!list) fail_at(*includes.node(), "include = [\"file.toml\", ...]");
    toml::array files = *list;
    doc.erase("include");
    const auto base = std::filesystem::path(path).parent_path();
    for (const auto& f : files) {
        auto name = f.value<std::string>();
        if (!name) fail_at(f, "include entries are file names");
        const auto included = std::filesystem::path(*name).is_absolute() ? std::filesystem::path(*name) : base / *name;
        merge(doc, load(included.string(), depth + 1));
    }
    return doc;
}

}  // namespace

toml::table load_with_includes(const std::string& path) { return load(path, 0); }

}  // namespace hilgate::config
