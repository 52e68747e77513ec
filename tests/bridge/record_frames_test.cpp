// Raw frames in the record: ARINC-429 words and CAN frames (classic, extended, FD, remote) go in through
// on_frame and come back through sqlite3 byte for byte; the candump export parses back with the can-utils log
// reader into the same frames; a full frame queue is counted.
#include <doctest/doctest.h>

#include <sqlite3.h>
#include <fstream>
#include <string>
#include <vector>

#include "bridge/record/export.hpp"
#include "bridge/record/frame_block.hpp"
#include "bridge/record/frames.hpp"
#include "bridge/record/schema.hpp"
#include "bridge/record/sqlite_db.hpp"
#include "bridge/record/sqlite_recorder.hpp"
#include "drivers/can/candump_log.hpp"
#include "tests/bridge/record_fixture.hpp"

using namespace hilgate;
using record::test::query_int;
using record::test::query_text;
using record::test::TempDir;

namespace {

const std::string kCanBus = R"(
[[bus]]
name = "nav-can"
kind = "can"
interface = "vcan0"
)";

constexpr std::int64_t kT0 = 1'700'000'000'123'456'789;  // (1700000000.123456) in a candump log

std::vector<can::CanFrame> sample_frames() {
    std::vector<can::CanFrame> v(4);
    v[0].id = 0x123, v[0].len = 3, v[0].data = {0x11, 0x22, 0x33};
    v[1].id = 0x18FEF100, v[1].extended = true, v[1].len = 8;
    for (std::uint8_t i = 0; i < 8; ++i) v[1].data[i] = static_cast<std::uint8_t>(0xA0 + i);
    v[2].id = 0x456, v[2].fd = true, v[2].fd_flags = can::kFdBitRateSwitch, v[2].len = 12;
    for (std::uint8_t i = 0; i < 12; ++i) v[2].data[i] = i;
    v[3].id = 0x7FF, v[3].rtr = true, v[3].len = 4;
    for (std::size_t i = 0; i < v.size(); ++i)
        v[i].timestamp_ns = kT0 + static_cast<std::int64_t>(i) * 1'000'000;
    return v;
}

}  // namespace

TEST_CASE("record: raw ARINC-429 words and CAN frames read back through sqlite3") {
    TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path, "", kCanBus);
    const std::string path = dir.path + "/frames.db";
    auto rec = record::SqliteRecorder::open(path, config);
    // Pressure altitude 45000 ft, label 203 in wire order (0xC1 = 0203 reversed), received on bus 0.
    rec->on_frame(record::frame_record_of_word(0x657E40C1u, 2, 0, engine::FrameDirection::in, 1.5, kT0));
    const auto frames = sample_frames();
    for (const auto& f : frames)
        rec->on_frame(record::frame_record_of(f, 1, engine::FrameDirection::in, 2.0));
    rec->on_frame(record::frame_record_of(frames[0], 1, engine::FrameDirection::out, 2.5));
    rec->finish(record::RunTotals{}, engine::Summary{});
    CHECK(rec->counters().frames_written == 6);
    CHECK(rec->counters().frames_dropped == 0);

    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
    CHECK(query_text(db, "SELECT value FROM meta WHERE key = 'schema_version'") == std::to_string(record::kSchemaVersion));
    CHECK(query_text(db, "SELECT group_concat(name || ':' || kind || ':' || interface, ',') FROM buses") ==
          "adc-429:a429:" + dir.path + "/a429-adc,nav-can:can:vcan0");
    // One block for the batch: its first frame byte for byte as frame_block.hpp lays it out, written by hand:
    // bus 0, kind 0, direction 0, flags 2 (channel), len 4, id 131 (label 0203), 1.5 s (0x3FF8000000000000),
    // kT0 = 0x17979CFE3D85CD15 ns, then the word little-endian.
    CHECK(query_int(db, "SELECT count(*) FROM frame_blocks") == 1);
    CHECK(query_int(db, "SELECT count FROM frame_blocks") == 6);
    CHECK(query_text(db, "SELECT first_t_s || ' ' || last_t_s FROM frame_blocks") == "1.5 2.5");
    CHECK(query_text(db, "SELECT hex(substr(records, 1, 30)) FROM frame_blocks") ==
          "0000"
          "00"
          "00"
          "02"
          "04"
          "83000000"
          "000000000000F83F"
          "15CD853DFE9C9717"
          "C1407E65");
    CHECK(query_int(db, "SELECT value FROM counters WHERE scope = 'recorder' AND name = 'frames_written'") ==
          6);
    sqlite3_close(db);

    record::Database rdb(path, record::Database::Mode::read_only);
    std::vector<engine::FrameRecord> back;
    CHECK(record::for_each_recorded_frame(rdb, [&](const engine::FrameRecord& f) { back.push_back(f); }) ==
          6);
    REQUIRE(back.size() == 6);
    CHECK(record::word_of(back[0]) == 0x657E40C1u);
    CHECK(back[0].t_capture_ns == kT0);
    for (std::size_t i = 0; i < frames.size(); ++i) {
        CAPTURE(i);
        CHECK(back[i + 1].kind == engine::FrameKind::can_frame);
        CHECK(back[i + 1].bus == 1);
        CHECK(can::same_on_wire(record::can_frame_of(back[i + 1]), frames[i]));
    }
    CHECK(back[2].id == 0x98FEF100);  // extended: bit 31 set on the 29-bit id
    CHECK(back[3].flags == 3);        // FD | BRS
    CHECK(back[4].flags == 4);        // remote
    CHECK(back[5].direction == engine::FrameDirection::out);
}

TEST_CASE("record: a malformed frame block is refused, the frames before it kept") {
    engine::FrameRecord f{};
    f.kind = engine::FrameKind::can_frame, f.len = 8, f.id = 0x123;
    std::vector<std::uint8_t> block;
    record::append_frame(block, f);
    record::append_frame(block, f);
    CHECK(block.size() == 2 * (record::kFrameHeaderBytes + 8));
    std::size_t n = 0;
    const auto count = [&](const engine::FrameRecord&) { ++n; };
    CHECK(record::for_each_frame(block, count));
    CHECK(n == 2);
    n = 0;
    CHECK_FALSE(record::for_each_frame(std::span(block).first(block.size() - 1), count));  // truncated data
    CHECK(n == 1);
    n = 0;
    CHECK_FALSE(record::for_each_frame(std::span(block).first(record::kFrameHeaderBytes - 1), count));
    CHECK(n == 0);
    block[2] = 7;  // no such kind
    CHECK_FALSE(record::for_each_frame(block, count));
    block[2] = 1;
    block[5] = 65;  // longer than any frame
    CHECK_FALSE(record::for_each_frame(block, count));
}

TEST_CASE("record: the candump export parses back into the recorded frames") {
    TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path, "", kCanBus);
    const std::string path = dir.path + "/can.db";
    const auto frames = sample_frames();
    {
        auto rec = record::SqliteRecorder::open(path, config);
        for (const auto& f : frames)
            rec->on_frame(record::frame_record_of(f, 1, engine::FrameDirection::in, 0));
        rec->on_frame(record::frame_record_of_word(0x657E40C1u, 0, 0, engine::FrameDirection::in, 0, kT0));
        rec->finish(record::RunTotals{}, engine::Summary{});
    }
    record::Database db(path, record::Database::Mode::read_only);
    const std::string log = dir.path + "/can.log";
    CHECK(record::export_candump(db, log) == frames.size());  // the ARINC word is not a CAN frame
    std::ifstream in(log);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    REQUIRE(lines.size() == frames.size());
    // Written by hand from the can-utils format: seconds.microseconds, interface, 3-digit id, data.
    CHECK(lines[0] == "(1700000000.123456) vcan0 123#112233");
    CHECK(lines[2] == "(1700000000.125456) vcan0 456##1000102030405060708090A0B");
    CHECK(lines[3] == "(1700000000.126456) vcan0 7FF#R4");
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const auto parsed = can::parse_log_line(lines[i]);
        REQUIRE(parsed.has_value());
        REQUIRE(parsed->has_value());
        CHECK((*parsed)->interface == "vcan0");
        CHECK(can::same_on_wire((*parsed)->frame, frames[i]));
        CHECK((*parsed)->frame.timestamp_ns == frames[i].timestamp_ns / 1000 * 1000);  // microseconds
    }
    CHECK(record::export_candump(db, log, "out") == 0);
}

TEST_CASE("record: the ARINC-429 text export uses the raw words when the record has them") {
    TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path);
    const std::string path = dir.path + "/words.db";
    {
        auto rec = record::SqliteRecorder::open(path, config);
        rec->on_frame(record::frame_record_of_word(0x657E40C1u, 0, 0, engine::FrameDirection::in, 1.25, kT0));
        rec->on_frame(record::frame_record_of_word(0x657E40C1u, 0, 0, engine::FrameDirection::out, 1.5, kT0));
        rec->finish(record::RunTotals{}, engine::Summary{});
    }
    record::Database db(path, record::Database::Mode::read_only);
    const std::string text = dir.path + "/words.txt";
    CHECK(record::export_a429(db, text) == 2);
    std::ifstream in(text);
    std::string header, first, second;
    std::getline(in, header), std::getline(in, first), std::getline(in, second);
    // 0x657E40C1: label 203, SDI 0 (bits 9-10 of 0x...40C1 are 00), SSM 3 (bits 30-31 of 0x65... = 11).
    CHECK(first == "1.250000 adc-429 in 203 0 3 0x657E40C1");
    CHECK(second == "1.500000 adc-429 out 203 0 3 0x657E40C1");
}

TEST_CASE("record: a full frame queue drops, counts and records the drops") {
    TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path, "", kCanBus);
    const std::string path = dir.path + "/frame-overflow.db";
    record::RecorderOptions options;
    options.frame_capacity = 16;
    options.batch_rows = 1 << 20;
    options.flush_interval_ms = 60'000;
    auto rec = record::SqliteRecorder::open(path, config, options);
    const auto f = record::frame_record_of(sample_frames()[0], 1, engine::FrameDirection::in, 0);
    for (int i = 0; i < 1000; ++i) rec->on_frame(f);
    rec->finish(record::RunTotals{}, engine::Summary{});
    const auto c = rec->counters();
    CHECK(c.frames_queued + c.frames_dropped == 1000);
    CHECK(c.frames_dropped >= 1000 - 2 * 16);
    CHECK(c.frames_written == c.frames_queued);
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
    CHECK(query_int(db, "SELECT sum(count) FROM frame_blocks") ==
          static_cast<std::int64_t>(c.frames_written));
    CHECK(query_int(db, "SELECT value FROM counters WHERE scope = 'recorder' AND name = 'frames_dropped'") ==
          static_cast<std::int64_t>(c.frames_dropped));
    sqlite3_close(db);
}

TEST_CASE("record: wait_when_full (replay) loses nothing through a tiny queue") {
    TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path);
    const std::string path = dir.path + "/wait.db";
    record::RecorderOptions options;
    options.sample_capacity = 16;
    options.batch_rows = 8;
    options.wait_when_full = true;
    auto rec = record::SqliteRecorder::open(path, config, options);
    for (int i = 0; i < 3000; ++i) {
        engine::SampleRecord s{};
        s.t_capture_s = i;
        rec->on_sample(s);
    }
    rec->finish(record::RunTotals{}, engine::Summary{});
    CHECK(rec->counters().samples_dropped == 0);
    CHECK(rec->counters().samples_written == 3000);
}
