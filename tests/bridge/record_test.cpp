// The SQLite recorder: what goes in comes back through the sqlite3 API, a full queue is counted and recorded,
// a crash leaves the committed rows readable, and an engine run is recorded sample for sample.
#include <doctest/doctest.h>

#include <sqlite3.h>
#include <sys/wait.h>
#include <toml++/toml.h>
#include <unistd.h>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "bridge/record/sqlite_recorder.hpp"
#include "tests/bridge/record_fixture.hpp"

using namespace hilgate;
using record::test::query_int;
using record::test::query_text;
using record::test::TempDir;

TEST_CASE("record: samples, transitions, fault edges and the summary read back through sqlite3") {
    TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path);
    const std::string path = dir.path + "/run.db";
    auto rec = record::SqliteRecorder::open(path, config);
    for (int i = 0; i < 5000; ++i) {
        engine::SampleRecord s{};
        s.parameter = static_cast<std::size_t>(i % 2);
        s.t_capture_s = 0.01 * i;
        s.t_publish_ns = 1'700'000'000'000'000'000 + i;
        s.raw = 0x657E40C1u + static_cast<std::uint32_t>(i);
        s.measured = 1000.0 + i;
        s.expected = 1000.5 + i;
        s.sigma = 2.0;
        s.residual = -0.5;
        s.ratio = 0.01;
        s.health = i >= 4000 ? validate::Health::failed : validate::Health::ok;
        s.reasons = i >= 4000 ? validate::kResidual : 0;
        s.decision = {999.0 + i, engine::PublishStatus::ncd, i >= 4000};
        rec->on_sample(s);
    }
    rec->on_health({1, {40.0, validate::Health::ok, validate::Health::suspect, validate::kResidual}});
    rec->on_health({1, {40.5, validate::Health::suspect, validate::Health::failed, validate::kResidual}});
    rec->on_fault("baro bias", "baro.altitude_m", true, 39.0);
    rec->on_fault("baro bias", "baro.altitude_m", false, 45.0);
    engine::Summary summary;
    summary.faults.push_back({{"baro bias", "baro.altitude_m", "bias", 39.0, 45.0},
                              "baro_altitude",
                              40.5,
                              std::nullopt,
                              "residual"});
    record::RunTotals totals;
    totals.end_s = 50;
    totals.windows = {{"baro bias", "baro.altitude_m", "bias", 39.0, 45.0}};
    totals.counters = {{"bus:adc-429", "words_in", 5000}};
    rec->finish(totals, summary);
    const auto c = rec->counters();
    CHECK(c.samples_queued == 5000);
    CHECK(c.samples_written == 5000);
    CHECK(c.samples_dropped == 0);
    CHECK(c.events_written == 4);

    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
    CHECK(query_text(db, "PRAGMA journal_mode") == "wal");
    CHECK(query_int(db, "SELECT count(*) FROM samples") == 5000);
    CHECK(query_int(db, "SELECT count(*) FROM samples WHERE parameter = 1") == 2500);
    // Row 1234 as it was pushed: i = 1234 -> parameter 0, raw, values, decision.
    CHECK(query_int(db, "SELECT raw FROM samples WHERE t_publish_ns = 1700000000000001234") ==
          0x657E40C1 + 1234);
    CHECK(
        query_text(db,
                   "SELECT measured || ' ' || expected || ' ' || published FROM samples WHERE t_publish_ns = "
                   "1700000000000001234") == "2234.0 2234.5 2233.0");
    CHECK(
        query_int(db, "SELECT count(*) FROM samples WHERE health = 2 AND reasons = 1 AND substituted = 1") ==
        1000);
    CHECK(query_int(db, "SELECT count(*) FROM samples WHERE publish_status = 1") == 5000);
    CHECK(query_text(
              db, "SELECT group_concat(to_health, ',') FROM (SELECT to_health FROM health ORDER BY t_s)") ==
          "SUSPECT,FAILED");
    CHECK(query_text(db, "SELECT group_concat(active || '@' || t_s, ',') FROM faults") == "1@39.0,0@45.0");
    CHECK(query_text(
              db,
              "SELECT name || '|' || model || '|' || unit || '|' || source_kind || '|' || source_label FROM "
              "parameters WHERE idx = 1") == "baro_altitude|baro.altitude_m|m|a429|204");
    CHECK(query_text(db, "SELECT sensor FROM parameters WHERE idx = 0") == "adc");
    CHECK(query_text(db, "SELECT value FROM meta WHERE key = 'complete'") == "1");
    CHECK(query_text(db, "SELECT value FROM meta WHERE key = 'verdict'") == "PASS");
    CHECK(query_text(db, "SELECT value FROM meta WHERE key = 'bench'") == "record-test");
    CHECK(query_text(db, "SELECT text FROM config").find("record-test") != std::string::npos);
    CHECK(query_int(db, "SELECT value FROM counters WHERE scope = 'bus:adc-429' AND name = 'words_in'") ==
          5000);
    CHECK(query_int(db, "SELECT value FROM counters WHERE scope = 'recorder' AND name = 'samples_dropped'") ==
          0);
    CHECK(query_text(db, "SELECT detected_s || ' ' || ifnull(recovered_s, 'none') FROM outcomes") ==
          "40.5 none");
    CHECK(query_int(db, "SELECT count(*) FROM fault_windows WHERE end_s = 45.0") == 1);
    sqlite3_close(db);
    const bool wal_left =
        std::filesystem::exists(path + "-wal") && std::filesystem::file_size(path + "-wal") > 0;
    CHECK_FALSE(wal_left);  // finish() checkpoints: the record is one self-contained file
}

TEST_CASE("record: a full queue drops, counts and records the drops; nothing else is lost") {
    TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path);
    const std::string path = dir.path + "/overflow.db";
    record::RecorderOptions options;
    options.sample_capacity = 16;
    options.batch_rows = 1 << 20;        // never a "full batch" wake-up
    options.flush_interval_ms = 60'000;  // the writer sleeps after its first pass: the ring must overflow
    auto rec = record::SqliteRecorder::open(path, config, options);
    constexpr int kPushed = 1000;
    for (int i = 0; i < kPushed; ++i) {
        engine::SampleRecord s{};
        s.t_capture_s = i;
        rec->on_sample(s);
    }
    const auto before = rec->counters();
    CHECK(before.samples_queued + before.samples_dropped == kPushed);
    CHECK(before.samples_dropped >= kPushed - 2 * 16);  // at most one early drain of a 16-slot ring
    rec->finish(record::RunTotals{}, engine::Summary{});
    const auto after = rec->counters();
    CHECK(after.samples_written == after.samples_queued);

    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
    CHECK(query_int(db, "SELECT count(*) FROM samples") == static_cast<std::int64_t>(after.samples_queued));
    CHECK(query_int(db, "SELECT value FROM counters WHERE scope = 'recorder' AND name = 'samples_dropped'") ==
          static_cast<std::int64_t>(after.samples_dropped));
    CHECK(query_int(db, "SELECT value FROM counters WHERE scope = 'recorder' AND name = 'samples_queued'") +
              query_int(db,
                        "SELECT value FROM counters WHERE scope = 'recorder' AND name = 'samples_dropped'") ==
          kPushed);
    sqlite3_close(db);
}

TEST_CASE("record: the background writer is promoted once a queue passes half full, and only a live run's") {
    TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path);
    for (const bool replay : {false, true}) {
        record::RecorderOptions options;
        options.sample_capacity = 64;
        options.batch_rows = 1 << 20;       // no early batch
        options.flush_interval_ms = 1'000;  // a timed one each second
        options.wait_when_full = replay;
        auto rec =
            record::SqliteRecorder::open(dir.path + (replay ? "/replay.db" : "/live.db"), config, options);
        engine::SampleRecord s{};
        rec->on_sample(s);
        // Once the writer has written the first sample it sleeps for up to a second: the burst below fills
        // the queue past half before it looks again.
        for (int i = 0; i < 2000 && rec->counters().samples_written == 0; ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        REQUIRE(rec->counters().samples_written == 1);
        for (int i = 0; i < 40; ++i) rec->on_sample(s);
        rec->finish(record::RunTotals{}, engine::Summary{});
        const auto c = rec->counters();
        CAPTURE(replay);
        CHECK(c.samples_written == 41);
        CHECK(c.writer_promotions == (replay ? 0u : 1u));  // replay's writer never left normal priority
    }
}

TEST_CASE("record: a process that dies without finish() leaves the committed batches readable") {
    TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path);
    const std::string path = dir.path + "/crash.db";
    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        auto rec = record::SqliteRecorder::open(path, config).release();  // never destroyed: a crash
        for (int i = 0; i < 3000; ++i) {
            engine::SampleRecord s{};
            s.t_capture_s = i;
            rec->on_sample(s);
        }
        while (rec->counters().samples_written < 3000) std::this_thread::yield();
        std::_Exit(0);  // no destructor, no finish, no atexit: the WAL is left as a crash leaves it
    }
    int status = 0;
    REQUIRE(waitpid(child, &status, 0) == child);
    REQUIRE(WIFEXITED(status));
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
    CHECK(query_int(db, "SELECT count(*) FROM samples") == 3000);
    CHECK(query_text(db, "SELECT value FROM meta WHERE key = 'complete'") == "0");
    CHECK(query_int(db, "SELECT count(*) FROM parameters") == 2);
    sqlite3_close(db);
}

TEST_CASE(
    "record: dropped without finish() (an exception unwinding the run) still flushes, marked incomplete") {
    TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path);
    const std::string path = dir.path + "/unwound.db";
    {
        auto rec = record::SqliteRecorder::open(path, config);
        for (int i = 0; i < 700; ++i) {
            engine::SampleRecord s{};
            rec->on_sample(s);
        }
    }
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
    CHECK(query_int(db, "SELECT count(*) FROM samples") == 700);
    CHECK(query_text(db, "SELECT value FROM meta WHERE key = 'complete'") == "0");
    CHECK(query_int(db, "SELECT count(*) FROM meta WHERE key = 'verdict'") == 0);
    CHECK(query_int(db, "SELECT value FROM counters WHERE scope = 'recorder' AND name = 'samples_written'") ==
          700);
    sqlite3_close(db);
}

TEST_CASE("record: an unwritable path is an error at open, not a silent run without a record") {
    TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path);
    CHECK_THROWS(record::SqliteRecorder::open(dir.path + "/no/such/dir/run.db", config));
}
