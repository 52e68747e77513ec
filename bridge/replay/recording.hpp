#pragma once
// What replay reads from a RUN.db: the configuration it ran with, the fault campaign as it happened, the end
// time, and the samples streamed in arrival order (a long run does not have to fit in memory).
#include <fmt/format.h>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "bridge/engine/campaign.hpp"
#include "bridge/record/sqlite_db.hpp"
#include "bridge/replay/recorded_stream.hpp"

namespace hilgate::replay {

struct RecordingInfo {
    std::string config_text;  // TOML, includes merged
    std::string config_path;  // as the run was given it
    std::string bench;
    double end_s = 0;
    std::uint64_t samples = 0;
    std::vector<engine::FaultWindow> windows;
};

// Throws RecordError when `db` is not a hilgate record.
RecordingInfo read_info(record::Database& db);

// Calls f(const RecordedSample&) for every measured sample in arrival order; returns how many.
template <typename F>
std::uint64_t for_each_sample(record::Database& db, F&& f) {
    // Records before schema 3 have no t_decided_s: the capture time stands in.
    const char* decided = db.has_column("samples", "t_decided_s") ? "t_decided_s" : "t_capture_s";
    auto q =
        db.prepare(fmt::format("SELECT parameter, t_capture_s, measured, raw, t_publish_ns, health, {} FROM "
                               "samples WHERE {} ORDER BY "
                               "rowid",
                               decided, record::measured_samples(db)));
    std::uint64_t n = 0;
    while (q.step()) {
        // SQLite stores a NaN (a CAN NODATA / ERROR sample) as NULL, which column_double would read as 0.
        const double measured = q.is_null(2) ? std::numeric_limits<double>::quiet_NaN() : q.real(2);
        f(RecordedSample{static_cast<std::uint32_t>(q.integer(0)), q.real(1), measured,
                         static_cast<std::uint32_t>(q.integer(3)), q.integer(4),
                         static_cast<std::uint8_t>(q.integer(5)), q.real(6)});
        ++n;
    }
    return n;
}

}  // namespace hilgate::replay
