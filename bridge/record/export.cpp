#include "bridge/record/export.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "bridge/record/sqlite_db.hpp"
#include "bridge/record/frames.hpp"
#include "drivers/arinc429/word.hpp"
#include "drivers/can/candump_log.hpp"

namespace hilgate::record {

namespace {

constexpr const char* kTables[] = {"meta",   "config",        "parameters", "samples",      "health",
                                   "faults", "fault_windows", "outcomes",   "false_alarms", "counters",
                                   "buses",  "frames"};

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

namespace {

std::size_t export_a429_frames(Database& db, std::ofstream& out) {
    out << "# t_capture_s bus dir label sdi ssm word (raw frames; words in wire order: bit 0 is ARINC bit 1)\n";
    auto q = db.prepare(
        "SELECT f.t_capture_s, b.name, f.direction, f.data FROM frames f JOIN buses b ON b.idx = f.bus "
        "WHERE f.kind = 0 ORDER BY f.rowid");
    std::size_t words = 0;
    while (q.step()) {
        const auto bytes = q.blob(3);
        std::uint32_t w = 0;
        for (std::size_t i = 0; i < std::min<std::size_t>(bytes.size(), 4); ++i)
            w |= static_cast<std::uint32_t>(bytes[i]) << (8 * i);
        out << fmt::format("{:.6f} {} {} {} {} {} {}\n", q.real(0), q.text(1), q.integer(2) ? "out" : "in",
                           a429::format_label(a429::label_of(w)), a429::sdi_of(w), a429::ssm_of(w),
                           a429::format_word(w));
        ++words;
    }
    return words;
}

bool has_rows(Database& db, const char* table, const char* where) {
    if (!db.has_table(table)) return false;
    auto q = db.prepare(fmt::format("SELECT 1 FROM {} WHERE {} LIMIT 1", table, where));
    return q.step();
}

}  // namespace

std::size_t export_candump(Database& db, const std::string& path, const std::string& direction) {
    if (direction != "in" && direction != "out" && direction != "both")
        throw RecordError("direction is in, out or both, not '" + direction + "'");
    auto out = open_out(path);
    if (!db.has_table("frames")) return 0;  // a schema 1 record: no raw frames
    auto q = db.prepare(
        "SELECT f.t_capture_ns, coalesce(nullif(b.interface, ''), b.name), f.id, f.flags, f.len, f.data, "
        "f.direction FROM frames f JOIN buses b ON b.idx = f.bus WHERE f.kind = 1 ORDER BY f.rowid");
    std::size_t frames = 0;
    can::LogLineBuffer line;
    while (q.step()) {
        const auto dir = q.integer(6);
        if ((direction == "in" && dir != 0) || (direction == "out" && dir != 1)) continue;
        engine::FrameRecord r{};
        r.id = static_cast<std::uint32_t>(q.integer(2));
        r.flags = static_cast<std::uint8_t>(q.integer(3));
        const auto bytes = q.blob(5);
        r.len = static_cast<std::uint8_t>(std::min<std::size_t>(bytes.size(), sizeof r.data));
        std::copy_n(bytes.data(), r.len, r.data);
        if (r.flags & kFrameRemote) r.len = static_cast<std::uint8_t>(q.integer(4));  // the requested length
        r.t_capture_ns = q.integer(0);
        std::string iface = q.text(1);
        // A device path (a pty or a serial port) is no interface name: use the last path element.
        if (const auto slash = iface.rfind('/'); slash != std::string::npos) iface = iface.substr(slash + 1);
        out << can::format_log_line(can_frame_of(r), iface, line) << '\n';
        ++frames;
    }
    return frames;
}

std::size_t export_a429(Database& db, const std::string& path) {
    auto out = open_out(path);
    if (has_rows(db, "frames", "kind = 0")) return export_a429_frames(db, out);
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
