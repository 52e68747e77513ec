// The emulator's transmit list: parsing with file:line errors, and the runner on virtual time.
#include <doctest/doctest.h>

#include <string>

#include "bridge/a429/schedule.hpp"

using namespace hilgate::a429;

namespace {
std::string error_of(std::string_view text) {
    auto s = parse_schedule(text, "s.toml", LabelDb::builtin());
    REQUIRE_FALSE(s.has_value());
    return s.error();
}
}  // namespace

TEST_CASE("schedule: the example file parses into its seven words") {
    auto s =
        load_schedule(std::string(HILGATE_SOURCE_DIR) + "/examples/a429-schedule.toml", LabelDb::builtin());
    REQUIRE_MESSAGE(s.has_value(), (s ? std::string() : s.error()));  // error() of a success is UB
    REQUIRE(s->words.size() == 7);
    CHECK(s->words[0].def->name == "pressure_altitude");
    CHECK(s->words[0].source.kind == SourceKind::ramp);
    CHECK(s->words[3].rate_hz == doctest::Approx(2.5));  // period_ms = 400
    CHECK(s->words[4].ssm == 1u);                        // no_computed_data in the BNR table
    CHECK(s->words[5].def->equipment == "irs");
    CHECK(s->words[5].channel == 1);
}

TEST_CASE("schedule: configuration errors name the line") {
    CHECK(error_of("[[word]]\nlabel = \"203\"\nrate_hz = 1\nvalu = 3\n") == "s.toml:4: unknown key 'valu'");
    CHECK(error_of("[[word]]\nlabel = \"203\"\nrate_hz = 1\nvalue = 200000\n")
              .starts_with("s.toml:1: value 200000"));
    CHECK(error_of("\n[[word]]\nlabel = \"203\"\nrate_hz = 1\nsource = \"model\"\n")
              .find("s.toml:2: source = \"model\" is not available yet") == 0);
    CHECK(error_of("[[word]]\nlabel = \"310\"\nsdi = 1\nrate_hz = 1\nvalue = 0\n").find("bits 9-10") !=
          std::string::npos);
    CHECK(error_of("[[word]]\nlabel = \"777\"\nrate_hz = 1\nvalue = 0\n").find("three octal digits") !=
          std::string::npos);
    CHECK(
        error_of("[[word]]\nlabel = \"203\"\nrate_hz = 1\nperiod_ms = 5\nvalue = 0\n").find("exactly one") !=
        std::string::npos);
    CHECK(error_of("[[word]]\nlabel = \"203\"\nequipment = \"irs\"\nrate_hz = 1\nvalue = 0\n")
              .find("not in the label database") != std::string::npos);
    CHECK(error_of("[[word]]\nlabel = \"203\"\nrate_hz = 1\nsource = \"sine\"\noffset = 131000\namplitude = "
                   "500\nperiod_s = 1\n")
              .find("does not fit") != std::string::npos);
    CHECK(error_of("[[word]\n").starts_with("s.toml:1:"));
}

TEST_CASE("runner: due times, order, values and timestamps on virtual time") {
    auto s = parse_schedule(
        "[[word]]\nlabel = \"203\"\nrate_hz = 20\nsource = \"ramp\"\nfrom = 0\nto = 1000\nperiod_s = 10\n"
        "[[word]]\nlabel = \"213\"\nrate_hz = 5\nvalue = -56.5\nchannel = 1\n",
        "s.toml", LabelDb::builtin());
    REQUIRE(s.has_value());
    ScheduleRunner runner(*s);
    std::vector<ReceivedWord> out;
    runner.run_until(1.0, [&](const ReceivedWord& w) { out.push_back(w); });
    REQUIRE(out.size() == 21 + 6);  // t = 0, 0.05, ..., 1.0 and 0, 0.2, ..., 1.0
    for (std::size_t i = 1; i < out.size(); ++i) CHECK(*out[i - 1].timestamp_us <= *out[i].timestamp_us);
    CHECK(runner.next_due_s() == doctest::Approx(1.05));
    // the 203 word at t = 0.5 s carries 50 ft: data 50 << 11, SSM 3, label 0xC1, odd parity -> 0xE00190C1
    bool found = false;
    for (const auto& w : out)
        if (*w.timestamp_us == 500000 && label_of(w.word) == 0203) {
            CHECK(w.word == 0xE00190C1u);
            found = true;
        }
    CHECK(found);
    for (const auto& w : out) CHECK(w.channel == (label_of(w.word) == 0213 ? 1 : 0));
}

TEST_CASE("runner: bad_parity_every flips every Nth word only") {
    auto s = parse_schedule("[[word]]\nlabel = \"212\"\nrate_hz = 10\nvalue = 0\nbad_parity_every = 3\n",
                            "s.toml", LabelDb::builtin());
    REQUIRE(s.has_value());
    ScheduleRunner runner(*s);
    std::vector<bool> ok;
    runner.run_until(0.85, [&](const ReceivedWord& w) { ok.push_back(parity_ok(w.word)); });
    CHECK(ok == std::vector<bool>{true, true, false, true, true, false, true, true, false});
    CHECK(runner.counters().bad_parity == 3);
}

TEST_CASE("value sources: ramp is a sawtooth, sine has its phase") {
    ValueSource ramp{SourceKind::ramp, 0, 10, 20, 0, 0, 0, 4};
    CHECK(ramp.at(0) == doctest::Approx(10));
    CHECK(ramp.at(1) == doctest::Approx(12.5));
    CHECK(ramp.at(5) == doctest::Approx(12.5));
    ValueSource sine{SourceKind::sine, 0, 0, 0, 100, 5, 90, 2};
    CHECK(sine.at(0) == doctest::Approx(105));
    CHECK(sine.at(1) == doctest::Approx(95));
    CHECK(sine.lowest() == doctest::Approx(95));
}
