#include "bridge/record/export.hpp"

#include <fmt/format.h>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "bridge/record/sqlite_db.hpp"
#include "drivers/arinc429/word.hpp"

namespace hilgate::record {

namespace {

constexpr const char* kTables[] = {"meta",   "config",        "parameters", "samples",      "health",
                                   "faults", "fault_windows", "outcomes",   "false_alarms", "counters"};

std::ofstream open_out(const std::string& path) {
    std::ofstream out(path);
    if (!out) throw RecordError(path + ": cannot write");
    return out;
}

// Reals as the shortest text that reads back to the same double; the rest as SQLite's text.
std::string field(const Statement& q, int col) {
    if (q.is_null(col)) return "";
    if (q.is_real(col)) return fmt::format("{}", q.real(col));
    return csv_field(q.text(col));
}

std::size_t write_query(Statement& q, std::ofstream& out) {
    std::size_t rows = 0;
    for (int c = 0; c < q.columns(); ++c) out << (c ? "," : "") << q.column_name(c);
    out << '\n';
    while (q.step()) {
        for (int c = 0; c < q.columns(); ++c) out << (c ? "," : "") << field(q, c);
        out << '\n';
        ++rows;
    }
    return rows;
}

// A parameter name as a file name: anything but [A-Za-z0-9_.-] becomes '_'.
std::string file_name(std::string name) {
    for (char& c : name)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) c = '_';
    return name;
}

}  // namespace

std::string csv_field(const std::string& text) {
    if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
    std::string out = "\"";
    for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + '"';
}

std::size_t export_csv(Database& db, const std::string& dir, bool per_parameter) {
    std::filesystem::create_directories(dir);
    std::size_t files = 0;
    for (const char* table : kTables) {
        if (!db.has_table(table)) continue;
        auto q = db.prepare(fmt::format("SELECT * FROM {} ORDER BY rowid", table));
        auto out = open_out(dir + "/" + table + ".csv");
        write_query(q, out);
        ++files;
    }
    if (!per_parameter) return files;
    std::filesystem::create_directories(dir + "/samples");
    for (auto p = db.prepare("SELECT idx, name FROM parameters ORDER BY idx"); p.step();) {
        auto q = db.prepare(
            "SELECT t_capture_s, t_publish_ns, raw, measured, expected, sigma, residual, ratio, health, "
            "reasons, published, publish_status, substituted FROM samples WHERE parameter = ? ORDER BY "
            "rowid");
        q.bind(1, p.integer(0));
        auto out = open_out(dir + "/samples/" + file_name(p.text(1)) + ".csv");
        write_query(q, out);
        ++files;
    }
    return files;
}

std::size_t export_a429(Database& db, const std::string& path) {
    auto out = open_out(path);
    out << "# t_capture_s bus label sdi ssm word parameter (words in wire order: bit 0 is ARINC bit 1)\n";
    auto q = db.prepare(
        "SELECT s.t_capture_s, p.source_bus, s.raw, p.name FROM samples s JOIN parameters p "
        "ON p.idx = s.parameter WHERE p.source_kind = 'a429' ORDER BY s.rowid");
    std::size_t words = 0;
    while (q.step()) {
        const auto w = static_cast<a429::Word>(q.integer(2));
        out << fmt::format("{:.6f} {} {} {} {} {} {}\n", q.real(0), q.text(1),
                           a429::format_label(a429::label_of(w)), a429::sdi_of(w), a429::ssm_of(w),
                           a429::format_word(w), q.text(3));
        ++words;
    }
    return words;
}

}  // namespace hilgate::record
