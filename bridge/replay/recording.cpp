#include "bridge/replay/recording.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>

namespace hilgate::replay {

RecordingInfo read_info(record::Database& db) {
    for (const char* t : {"meta", "config", "samples", "fault_windows"})
        if (!db.has_table(t))
            throw record::RecordError(db.path() + ": not a hilgate record (no " + t + " table)");
    RecordingInfo info;
    for (auto q = db.prepare("SELECT path, text FROM config LIMIT 1"); q.step();) {
        info.config_path = q.text(0);
        info.config_text = q.text(1);
    }
    if (info.config_text.empty())
        throw record::RecordError(db.path() + ": the record holds no configuration");
    for (auto q = db.prepare("SELECT key, value FROM meta WHERE key IN ('bench', 'end_s')"); q.step();) {
        if (q.text(0) == "bench")
            info.bench = q.text(1);
        else
            info.end_s = std::strtod(q.text(1).c_str(), nullptr);
    }
    for (auto q = db.prepare(std::string("SELECT count(*), max(t_capture_s) FROM samples WHERE ") +
                             record::measured_samples(db));
         q.step();) {
        info.samples = static_cast<std::uint64_t>(q.integer(0));
        info.end_s = std::max(info.end_s, q.is_null(1) ? 0.0 : q.real(1));  // a crashed run has no end_s
    }
    for (auto q = db.prepare("SELECT name, target, type, start_s, end_s FROM fault_windows ORDER BY rowid");
         q.step();)
        info.windows.push_back({q.text(0), q.text(1), q.text(2), q.real(3),
                                q.is_null(4) ? std::numeric_limits<double>::infinity() : q.real(4)});
    return info;
}

}  // namespace hilgate::replay
