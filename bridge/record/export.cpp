#include "bridge/record/export.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <vector>

#include "bridge/record/frame_block.hpp"
#include "bridge/record/frames.hpp"
#include "bridge/record/sqlite_db.hpp"
#include "drivers/arinc429/word.hpp"
#include "drivers/can/candump_log.hpp"

namespace hilgate::record {

namespace {

constexpr const char* kTables[] = {"meta",         "config",   "parameters",    "samples",
                                   "health",       "faults",   "fault_windows", "outcomes",
                                   "false_alarms", "counters", "buses"};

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

std::vector<std::string> bus_column(Database& db, const char* column) {
    std::vector<std::string> v;
    if (!db.has_table("buses")) return v;
    for (auto q = db.prepare(fmt::format("SELECT idx, {} FROM buses", column)); q.step();) {
        const auto idx = static_cast<std::size_t>(q.integer(0));
        if (idx >= v.size()) v.resize(idx + 1);
        v[idx] = q.text(1);
    }
    return v;
}

std::string bus_of(const std::vector<std::string>& names, std::uint16_t bus) {
    return bus < names.size() ? names[bus] : fmt::format("bus{}", bus);
}

std::size_t export_frames_csv(Database& db, const std::string& path) {
    auto out = open_out(path);
    out << "bus,kind,direction,id,flags,len,data,t_capture_s,t_capture_ns\n";
    return for_each_recorded_frame(db, [&](const engine::FrameRecord& f) {
        out << fmt::format("{},{},{},{},{},{},", f.bus, static_cast<int>(f.kind),
                           static_cast<int>(f.direction), f.id, f.flags, f.len);
        for (std::uint8_t i = 0; i < f.len; ++i) out << fmt::format("{:02X}", f.data[i]);
        out << fmt::format(",{},{}\n", f.t_capture_s, f.t_capture_ns);
    });
}

// A schema 2 record's frames, one row each.
std::size_t for_each_frame_row(Database& db, const std::function<void(const engine::FrameRecord&)>& f) {
    auto q = db.prepare(
        "SELECT bus, kind, direction, id, flags, len, data, t_capture_s, t_capture_ns FROM frames ORDER BY "
        "rowid");
    std::size_t n = 0;
    while (q.step()) {
        engine::FrameRecord r{};
        r.bus = static_cast<std::uint16_t>(q.integer(0));
        r.kind = q.integer(1) ? engine::FrameKind::can_frame : engine::FrameKind::a429_word;
        r.direction = q.integer(2) ? engine::FrameDirection::out : engine::FrameDirection::in;
        r.id = static_cast<std::uint32_t>(q.integer(3));
        r.flags = static_cast<std::uint8_t>(q.integer(4));
        const auto bytes = q.blob(6);
        r.len = static_cast<std::uint8_t>(std::min<std::size_t>(bytes.size(), sizeof r.data));
        std::copy_n(bytes.data(), r.len, r.data);
        if (r.flags & kFrameRemote) r.len = static_cast<std::uint8_t>(q.integer(5));  // the requested length
        r.t_capture_s = q.real(7);
        r.t_capture_ns = q.integer(8);
        f(r);
        ++n;
    }
    return n;
}

}  // namespace

std::size_t for_each_recorded_frame(Database& db, const std::function<void(const engine::FrameRecord&)>& f) {
    if (!db.has_table("frame_blocks")) return db.has_table("frames") ? for_each_frame_row(db, f) : 0;
    std::size_t n = 0;
    for (auto q = db.prepare("SELECT rowid, records FROM frame_blocks ORDER BY rowid"); q.step();)
        if (!for_each_frame(q.blob(1), [&](const engine::FrameRecord& r) { f(r), ++n; }))
            throw RecordError(
                fmt::format("{}: frame block {} is malformed (after {} frames)", db.path(), q.integer(0), n));
    return n;
}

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
    if (db.has_table("frame_blocks") || db.has_table("frames")) {
        export_frames_csv(db, dir + "/frames.csv");
        ++files;
    }
    if (!per_parameter) return files;
    std::filesystem::create_directories(dir + "/samples");
    const std::string sql =
        "SELECT t_capture_s, t_publish_ns, raw, measured, expected, sigma, residual, ratio, health, reasons, "
        "published, publish_status, substituted" +
        std::string(db.has_column("samples", "silent") ? ", silent" : "") +
        " FROM samples WHERE parameter = ? ORDER BY rowid";
    for (auto p = db.prepare("SELECT idx, name FROM parameters ORDER BY idx"); p.step();) {
        auto q = db.prepare(sql);
        q.bind(1, p.integer(0));
        auto out = open_out(dir + "/samples/" + file_name(p.text(1)) + ".csv");
        write_query(q, out);
        ++files;
    }
    return files;
}

namespace {

std::size_t export_a429_frames(Database& db, std::ofstream& out) {
    out << "# t_capture_s bus dir label sdi ssm word (raw frames; words in wire order: bit 0 is ARINC bit "
           "1)\n";
    const auto names = bus_column(db, "name");
    std::size_t words = 0;
    for_each_recorded_frame(db, [&](const engine::FrameRecord& f) {
        if (f.kind != engine::FrameKind::a429_word) return;
        const std::uint32_t w = word_of(f);
        out << fmt::format("{:.6f} {} {} {} {} {} {}\n", f.t_capture_s, bus_of(names, f.bus),
                           f.direction == engine::FrameDirection::out ? "out" : "in",
                           a429::format_label(a429::label_of(w)), a429::sdi_of(w), a429::ssm_of(w),
                           a429::format_word(w));
        ++words;
    });
    return words;
}

}  // namespace

std::size_t export_candump(Database& db, const std::string& path, const std::string& direction) {
    if (direction != "in" && direction != "out" && direction != "both")
        throw RecordError("direction is in, out or both, not '" + direction + "'");
    auto out = open_out(path);
    // The bus's kernel interface when it has one; a device path (a pty, a serial port) is no interface name.
    auto ifaces = bus_column(db, "coalesce(nullif(interface, ''), name)");
    for (auto& i : ifaces)
        if (const auto slash = i.rfind('/'); slash != std::string::npos) i = i.substr(slash + 1);
    std::size_t frames = 0;
    can::LogLineBuffer line;
    for_each_recorded_frame(db, [&](const engine::FrameRecord& f) {
        if (f.kind != engine::FrameKind::can_frame) return;
        const bool out_dir = f.direction == engine::FrameDirection::out;
        if ((direction == "in" && out_dir) || (direction == "out" && !out_dir)) return;
        out << can::format_log_line(can_frame_of(f), bus_of(ifaces, f.bus), line) << '\n';
        ++frames;
    });
    return frames;
}

std::size_t export_a429(Database& db, const std::string& path) {
    {
        auto out = open_out(path);
        if (const auto words = export_a429_frames(db, out)) return words;
    }
    auto out = open_out(path);  // no raw words (older records, ports that report none): the validated ones
    out << "# t_capture_s bus label sdi ssm word parameter (words in wire order: bit 0 is ARINC bit 1)\n";
    auto q = db.prepare(
        "SELECT s.t_capture_s, p.source_bus, s.raw, p.name FROM samples s JOIN parameters p "
        "ON p.idx = s.parameter WHERE p.source_kind = 'a429' AND " +
        std::string(measured_samples(db)) + " ORDER BY s.rowid");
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
