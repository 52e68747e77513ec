// Replay: a recorded engine run re-validated with its own configuration reproduces the live decisions; with a
// wider gate the injected bias goes undetected, as r / sigma says it must; the SSM of a raw ARINC-429 word is
// read as the port reads it; a candump log goes onto a CAN bus with its timing scaled.
#include <doctest/doctest.h>

#include <sqlite3.h>
#include <sstream>
#include <string>
#include <vector>

#include "bridge/engine/engine.hpp"
#include "bridge/engine/summary.hpp"
#include "bridge/record/sqlite_db.hpp"
#include "bridge/record/sqlite_recorder.hpp"
#include "bridge/replay/can_log_player.hpp"
#include "bridge/replay/recording.hpp"
#include "bridge/replay/replayer.hpp"
#include "drivers/can/loopback.hpp"
#include "tests/bridge/record_fixture.hpp"

using namespace hilgate;

namespace {

const std::string kBias = R"(
[[fault]]
target = "baro.altitude_m"
type = "bias"
value = 400.0
start_s = 15
end_s = 25
)";

// A 40 s emulated run with a 400 m bias on baro altitude from 15 s to 25 s, recorded into `path`.
std::vector<engine::HealthEvent> record_run(const config::BridgeConfig& config, const std::string& path) {
    return record::test::record_engine_run(config, path).events;
}

struct Replayed {
    std::vector<engine::HealthEvent> events;
    engine::Summary summary;
    std::uint64_t samples = 0;
};

Replayed replay_with(const config::BridgeConfig& config, const std::string& path) {
    record::Database db(path, record::Database::Mode::read_only);
    const auto info = replay::read_info(db);
    replay::Replayer r(config, info.windows);
    replay::for_each_sample(db, [&](const replay::RecordedSample& s) { r.feed(s); });
    r.finish(info.end_s);
    return {r.events(), r.summary(), r.samples()};
}

}  // namespace

TEST_CASE("replay: the recorded configuration reproduces the live run's transitions") {
    record::test::TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path, "speed = 20\nduration_s = 40\n", kBias);
    const std::string path = dir.path + "/run.db";
    const auto live = record_run(config, path);
    REQUIRE_FALSE(live.empty());  // the bias was detected live
    const auto replayed = replay_with(config, path);
    CHECK(replayed.samples > 1000);
    REQUIRE(replayed.events.size() == live.size());
    for (std::size_t i = 0; i < live.size(); ++i) {
        CHECK(replayed.events[i].parameter == live[i].parameter);
        CHECK(replayed.events[i].transition.to == live[i].transition.to);
        CHECK(replayed.events[i].transition.t_s == doctest::Approx(live[i].transition.t_s).epsilon(1e-12));
    }
    REQUIRE(replayed.summary.faults.size() == 1);
    CHECK(replayed.summary.faults[0].detected_s.has_value());
    // 400 m against a few metres of sigma: FAILED within confirm_s (0.5 s) and one word interval of 15 s.
    CHECK(*replayed.summary.faults[0].detected_s >= 15.0);
    CHECK(*replayed.summary.faults[0].detected_s < 15.0 + 0.5 + 0.2);
    CHECK(replayed.summary.passed());
}

TEST_CASE(
    "record and replay: what went out while a source was silent is a row of its own, not a measurement") {
    record::test::TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path, "speed = 20\nduration_s = 30\n", R"(
[[fault]]
target = "baro.altitude_m"
type = "dropout"
start_s = 10
end_s = 20
)");
    const std::string path = dir.path + "/run.db";
    record_run(config, path);
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
    using record::test::query_int;
    // The baro words stop for 10 s: the bridge keeps the system under test fed on the tick, flagged, and the
    // record says so - no raw word, no measured value, never sent as normal data.
    const auto silent = query_int(db, "SELECT count(*) FROM samples WHERE silent = 1");
    CHECK(silent > 20);
    CHECK(query_int(db, "SELECT count(*) FROM samples WHERE silent = 1 AND parameter <> 1") == 0);
    CHECK(
        query_int(
            db, "SELECT count(*) FROM samples WHERE silent = 1 AND (t_capture_s < 10 OR t_capture_s > 21)") ==
        0);
    CHECK(query_int(db,
                    "SELECT count(*) FROM samples WHERE silent = 1 AND (measured IS NOT NULL OR raw <> 0)") ==
          0);
    CHECK(
        query_int(
            db, "SELECT count(*) FROM samples WHERE silent = 1 AND publish_status = 0 AND substituted = 0") ==
        0);
    CHECK(query_int(
              db,
              "SELECT count(*) FROM samples WHERE silent = 0 AND parameter = 1 AND t_capture_s > 10.2 AND "
              "t_capture_s < 20") == 0);
    const auto measured = query_int(db, "SELECT count(*) FROM samples WHERE silent = 0");
    sqlite3_close(db);

    // Replay feeds only the measurements, and its own ticks send (and record) the same silent values.
    const std::string again = dir.path + "/again.db";
    {
        record::Database rdb(path, record::Database::Mode::read_only);
        const auto info = replay::read_info(rdb);
        replay::Replayer r(config, info.windows);
        auto rec = record::SqliteRecorder::open(again, config);
        r.add_observer(rec.get());
        CHECK(replay::for_each_sample(rdb, [&](const replay::RecordedSample& s) { r.feed(s); }) ==
              static_cast<std::uint64_t>(measured));
        r.finish(info.end_s);
        rec->finish(record::RunTotals{}, r.summary());
    }
    REQUIRE(sqlite3_open_v2(again.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
    CHECK(query_int(db, "SELECT count(*) FROM samples WHERE silent = 0") == measured);
    CHECK(query_int(db, "SELECT count(*) FROM samples WHERE silent = 1") == silent);
    sqlite3_close(db);
}

TEST_CASE("replay: a gate wider than the bias over sigma leaves the fault undetected") {
    record::test::TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path, "speed = 20\nduration_s = 40\n", kBias);
    const std::string path = dir.path + "/run.db";
    record_run(config, path);
    // The same bench with gate_sigma = 1e6 on baro_altitude: 400 m / (1e6 sigma) is far below 1.
    std::ostringstream text;
    text << config.document;
    auto doc = toml::parse(text.str());
    doc["parameter"].as_array()->at(1).as_table()->insert_or_assign("gate_sigma", 1e6);
    const auto wide = config::parse_bridge_config(doc, "wide.toml");
    const auto replayed = replay_with(wide, path);
    REQUIRE(replayed.summary.faults.size() == 1);
    CHECK_FALSE(replayed.summary.faults[0].detected_s.has_value());
    CHECK_FALSE(replayed.summary.passed());
}

TEST_CASE("replay: the SSM and parity of the raw ARINC-429 word reach the validator") {
    record::test::TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path);
    const double t = 0.05;  // before the stream could be stale (no sample since 0 s)
    double expected = 0;
    {
        replay::Replayer probe(config, {});  // the models are deterministic: a probe tells the reference at t
        probe.feed({0, t, 0.0, 0x657E40C1u, 0, 0});
        expected = probe.channels()[0].last_expected();
    }
    replay::Replayer r(config, {});
    // Label 203 with SSM 3 (normal for BNR), odd parity (bit 32 set: 15 ones), the reference's value: OK.
    r.feed({0, t, expected, 0xE57E40C1u, 0, 0});
    CHECK(r.channels()[0].validator().health() == validate::Health::ok);
    // SSM 0 = failure warning for BNR labels: FAILED at once, reason failure; parity stays odd.
    r.feed({0, t + 0.05, expected, 0x857E40C1u, 0, 0});
    CHECK(r.channels()[0].validator().health() == validate::Health::failed);
    CHECK((r.channels()[0].validator().reasons() & validate::kParity) == 0);
    CHECK(r.channels()[0].validator().health() == validate::Health::failed);
    CHECK((r.channels()[0].validator().reasons() & validate::kFailure) != 0);
    // The even-parity word (14 ones) is a parity error.
    replay::Replayer q(config, {});
    q.feed({0, t, expected, 0x657E40C1u, 0, 0});
    CHECK((q.channels()[0].validator().reasons() & validate::kParity) != 0);
    // A sample of a parameter the configuration does not have is counted, not validated.
    r.feed({7, t + 0.1, 0.0, 0, 0, 0});
    CHECK(r.skipped() == 1);
    CHECK(r.samples() == 2);
}

TEST_CASE("replay: a candump log goes onto a CAN bus with its gaps divided by speed") {
    auto tx = can::LoopbackBus::open("replay-test");
    auto rx = can::LoopbackBus::open("replay-test");
    REQUIRE(tx);
    REQUIRE(rx);
    std::vector<double> waits;
    replay::CanLogPlayer player({{"", tx->get()}}, [&](double s) { waits.push_back(s); });
    std::istringstream log(
        "# a comment\n"
        "(1436509052.000000) can0 123#1122\n"
        "(1436509052.100000) can0 12345678#AABBCCDD\n"
        "(1436509052.bad) can0 123#11\n"
        "(1436509053.000000) can1 456##1000102030405060708090A0B\n");
    const auto c = player.play(log, 2.0);
    CHECK(c.lines == 5);
    CHECK(c.comments == 1);
    CHECK(c.bad_lines == 1);
    CHECK(c.first_bad_line == 4);
    CHECK(c.frames_sent == 3);
    REQUIRE(waits.size() == 3);
    CHECK(waits[0] == doctest::Approx(0.0));
    CHECK(waits[1] == doctest::Approx(0.05));  // 100 ms at speed 2
    CHECK(waits[2] == doctest::Approx(0.5));
    can::CanFrame f;
    REQUIRE((*rx)->receive(f).value());
    CHECK(f.id == 0x123);
    CHECK(f.len == 2);
    REQUIRE((*rx)->receive(f).value());
    CHECK(f.extended);
    CHECK(f.id == 0x12345678);
    REQUIRE((*rx)->receive(f).value());
    CHECK(f.fd);
    CHECK(f.len == 12);
}

TEST_CASE("replay: frames of an interface with no route are counted, not sent") {
    auto tx = can::LoopbackBus::open("replay-routes");
    REQUIRE(tx);
    replay::CanLogPlayer player({{"vcan0", tx->get()}}, [](double) {});
    std::istringstream log("(1.000000) vcan0 123#11\n(1.000001) vcan9 123#22\n");
    const auto c = player.play(log, 0);
    CHECK(c.frames_sent == 1);
    CHECK(c.unrouted == 1);
}
