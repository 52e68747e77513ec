#pragma once
// Shared by the record and report tests: a temporary directory, a small bench configuration, sqlite3 queries.
#include <sqlite3.h>
#include <toml++/toml.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/engine.hpp"
#include "bridge/record/sqlite_recorder.hpp"

namespace hilgate::record::test {

struct TempDir {
    std::string path;
    TempDir() {
        char tmpl[] = "/tmp/hilgate-record-XXXXXX";
        path = mkdtemp(tmpl);
    }
    ~TempDir() { std::filesystem::remove_all(path); }
    // Writes `text` into DIR/name; returns the file's path.
    std::string write(const std::string& name, const std::string& text) const {
        std::ofstream(path + "/" + name) << text;
        return path + "/" + name;
    }
};

// One emulated ARINC-429 bus with air data and baro altitude; `extra` is appended (faults).
inline config::BridgeConfig two_parameter_config(const std::string& dir, const std::string& bench = "",
                                                 const std::string& extra = "") {
    const std::string text = R"([bench]
name = "record-test"
)" + bench + R"(
[[bus]]
name = "adc-429"
kind = "a429"
pty = ")" + dir + R"(/a429-adc"
framing = "cobs"
emulate = true

[[sensor]]
name = "adc"
type = "air_data"
seed = 11

[[sensor]]
name = "baro"
type = "baro_altimeter"
seed = 12

[[parameter]]
name = "pressure_altitude"
model = "adc.pressure_altitude_m"
source = { bus = "adc-429", label = "203", equipment = "adc" }

[[parameter]]
name = "baro_altitude"
model = "baro.altitude_m"
source = { bus = "adc-429", label = "204", equipment = "adc" }
)" + extra;
    return config::parse_bridge_config(toml::parse(text, std::string_view("record-test.toml")),
                                       "record-test.toml");
}

// Runs an engine on `config` to its end, recording into `path` as `hilgate run` does (finished with its
// summary).
struct RecordedRun {
    std::vector<engine::HealthEvent> events;
    RecorderCounters counters;
};
inline RecordedRun record_engine_run(const config::BridgeConfig& config, const std::string& path) {
    engine::RunOptions options;
    options.live_status = false;
    engine::Engine e(config, options);
    auto rec = SqliteRecorder::open(path, config);
    e.add_observer(rec.get());
    e.run();
    rec->finish(e, engine::summarise(e));
    return {e.events(), rec->counters()};
}

inline std::int64_t query_int(sqlite3* db, const char* sql) {
    sqlite3_stmt* q = nullptr;
    if (sqlite3_prepare_v2(db, sql, -1, &q, nullptr) != SQLITE_OK) return -1;
    const std::int64_t v = sqlite3_step(q) == SQLITE_ROW ? sqlite3_column_int64(q, 0) : -1;
    sqlite3_finalize(q);
    return v;
}

inline std::string query_text(sqlite3* db, const char* sql) {
    sqlite3_stmt* q = nullptr;
    if (sqlite3_prepare_v2(db, sql, -1, &q, nullptr) != SQLITE_OK)
        return std::string("bad SQL: ") + sqlite3_errmsg(db);
    std::string v = "no row";
    if (sqlite3_step(q) == SQLITE_ROW)
        v = sqlite3_column_text(q, 0) ? reinterpret_cast<const char*>(sqlite3_column_text(q, 0)) : "NULL";
    sqlite3_finalize(q);
    return v;
}

}  // namespace hilgate::record::test
