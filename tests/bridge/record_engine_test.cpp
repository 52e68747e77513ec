// An engine run recorded end to end: every measurement the validators saw is a sample row, every health
// transition a health row, the fault campaign and its outcome are there. With HILGATE_RECORD_DB set the
// record is kept at that path (the report integration test renders it).
#include <doctest/doctest.h>

#include <sqlite3.h>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "bridge/engine/engine.hpp"
#include "bridge/engine/summary.hpp"
#include "bridge/record/sqlite_recorder.hpp"
#include "tests/bridge/record_fixture.hpp"

using namespace hilgate;
using record::test::query_int;
using record::test::query_text;

TEST_CASE("record: an engine run with a fault, sample for sample") {
    record::test::TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path, "speed = 20\nduration_s = 40\n", R"(
[[fault]]
target = "baro.altitude_m"
type = "bias"
value = 400.0
start_s = 15
end_s = 25
)");
    const char* keep = std::getenv("HILGATE_RECORD_DB");
    const std::string path = keep ? keep : dir.path + "/engine.db";
    engine::RunOptions options;
    options.live_status = false;
    engine::Engine e(config, options);
    auto rec = record::SqliteRecorder::open(path, config);
    e.add_observer(rec.get());
    e.run();
    const auto summary = engine::summarise(e);
    rec->finish(e, summary);
    REQUIRE(rec->counters().samples_dropped == 0);

    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
    for (std::size_t i = 0; i < e.channels().size(); ++i) {
        const auto expected = static_cast<std::int64_t>(e.channels()[i].validator().counters().samples);
        CHECK(expected > 0);
        const std::string sql = "SELECT count(*) FROM samples WHERE parameter = " + std::to_string(i);
        CHECK(query_int(db, sql.c_str()) == expected);
    }
    CHECK(query_int(db, "SELECT count(*) FROM health") == static_cast<std::int64_t>(e.events().size()));
    CHECK(query_int(db, "SELECT count(*) FROM faults") == 2);  // the window opened at 15 s and closed at 25 s
    CHECK(query_text(db, "SELECT group_concat(t_s >= 15 AND t_s < 15.1, '') FROM faults WHERE active = 1") ==
          "1");
    CHECK(query_int(db, "SELECT count(*) FROM outcomes WHERE parameter = 'baro_altitude'") == 1);
    CHECK(query_text(db, "SELECT value FROM meta WHERE key = 'verdict'") ==
          (summary.passed() ? "PASS" : "FAIL"));
    CHECK(query_int(db, "SELECT value FROM counters WHERE scope = 'engine' AND name = 'model_steps'") ==
          static_cast<std::int64_t>(e.model_steps()));
    CHECK(query_int(db, "SELECT value FROM counters WHERE scope = 'bus:adc-429' AND name = 'words_in'") ==
          static_cast<std::int64_t>(e.a429_ports()[0]->counters().words_in));
    // The wire word of pressure altitude carries label 203: the low byte is 0203 with its bits reversed
    // (0xC1).
    CHECK(query_int(db, "SELECT count(*) FROM samples WHERE parameter = 0 AND (raw & 255) != 193") == 0);
    sqlite3_close(db);
}
