// The monitor's per (channel, label, SDI) table on virtual time, against the label database's limits
// (label 203: 31.3-62.5 ms; 310: 100-200 ms, no SDI).
#include <doctest/doctest.h>

#include "bridge/a429/monitor_table.hpp"

using namespace hilgate::a429;

namespace {
constexpr Word kAlt50 = 0xE00190C1;  // 203, 50 ft, SSM normal, odd parity (hand-built)
ReceivedWord at_ts(Word w, std::uint32_t us, std::uint8_t channel = 0) {
    return {w, channel, us};
}
}  // namespace

TEST_CASE("monitor table: count, rate, intervals, value and status ok") {
    MonitorTable t(LabelDb::builtin().view());
    for (int i = 0; i < 20; ++i) t.add(at_ts(kAlt50, 50000u * i), 50000 * i);
    const auto rows = t.snapshot(1000000);
    REQUIRE(rows.size() == 1);
    const auto& r = rows[0];
    CHECK(r.key.label == 0203);
    CHECK(r.key.sdi == 0);
    CHECK(r.count == 20);
    CHECK(r.rate_hz == doctest::Approx(20));
    CHECK(*r.min_interval_ms == doctest::Approx(50));
    CHECK(*r.max_interval_ms == doctest::Approx(50));
    CHECK(r.status == IntervalStatus::ok);
    CHECK(*r.last.value == doctest::Approx(50));
    CHECK(r.parity_errors == 0);
}

TEST_CASE("monitor table: too fast, late within a window, then stale") {
    MonitorTable t(LabelDb::builtin().view());
    t.add(at_ts(kAlt50, 0), 0);
    t.add(at_ts(kAlt50, 20000), 20000);  // 20 ms < 31.3 ms * 0.9
    CHECK(t.snapshot(30000)[0].status == IntervalStatus::too_fast);
    t.add(at_ts(kAlt50, 100000), 100000);  // 80 ms > 62.5 ms * 1.1
    CHECK(t.snapshot(110000)[0].status == IntervalStatus::late);
    t.add(at_ts(kAlt50, 150000), 150000);
    CHECK(t.snapshot(160000)[0].status == IntervalStatus::ok);     // a fresh window
    CHECK(t.snapshot(230000)[0].status == IntervalStatus::stale);  // 80 ms of silence now
}

TEST_CASE("monitor table: converter timestamps win over host time, and wrap at 31 bits") {
    MonitorTable t(LabelDb::builtin().view());
    t.add(at_ts(kAlt50, 0x7FFFFFF0u), 0);
    t.add(at_ts(kAlt50, 0x00009C30u), 0);  // 16 µs to the wrap + 0x9C30 = 39,984 µs: 40 ms, host saw both at once
    const auto r = t.snapshot(1000)[0];
    CHECK(*r.min_interval_ms == doctest::Approx(40.0));
    MonitorTable host(LabelDb::builtin().view());
    host.add({kAlt50, 0, {}}, 0);
    host.add({kAlt50, 0, {}}, 45000);
    CHECK(*host.snapshot(50000)[0].max_interval_ms == doctest::Approx(45));
}

TEST_CASE("monitor table: rows per channel and SDI, no SDI for 20-bit labels, unknown labels, parity") {
    MonitorTable t(LabelDb::builtin().view());
    t.add(at_ts(kAlt50 ^ 0x80000100u, 0), 0);      // SDI 1 (bit 9 set, parity fixed back to odd)
    t.add(at_ts(kAlt50 ^ 0x80000200u, 0), 0);      // SDI 2
    t.add(at_ts(kAlt50, 0, 1), 0);                 // channel 1
    t.add(at_ts(kAlt50 ^ 0x80000000u, 0), 0);      // SDI 0 with bad parity
    t.add(at_ts(with_parity(0x00000313u), 0), 0);  // label 310 (0xC8 -> wire 0x13), bits 9-10 are data
    t.add(at_ts(with_parity(0x00000113u), 0), 0);
    t.add(at_ts(with_parity(0x000000FFu), 0), 0);  // label 377: not in the database
    const auto rows = t.snapshot(1000);
    REQUIRE(rows.size() == 6);
    CHECK(rows[0].key.label == 0203);
    CHECK(rows[0].key.sdi == 0);
    CHECK(rows[0].parity_errors == 1);
    CHECK(rows[1].key.sdi == 1);
    CHECK(rows[2].key.sdi == 2);
    CHECK(rows[3].key.label == 0310);
    CHECK(rows[3].key.sdi == -1);
    CHECK(rows[3].count == 2);
    CHECK(rows[4].key.label == 0377);
    CHECK(rows[4].status == IntervalStatus::unknown);
    CHECK_FALSE(rows[4].last.value.has_value());
    CHECK(rows[5].key.channel == 1);
}
