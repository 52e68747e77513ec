// hilgate campaign: the campaign file with file:line errors, one in-process cell against a live engine run of
// the same fault, a row whose acceptance cannot be met, the outputs (JUnit, journal) and the resume.
#include <doctest/doctest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "bridge/campaign/campaign_outputs.hpp"
#include "bridge/engine/engine.hpp"
#include "tests/bridge/record_fixture.hpp"

using namespace hilgate;

namespace {

struct Files {
    record::test::TempDir dir;
    std::string campaign(const std::string& body, const std::string& bench_extra = "") {
        std::ostringstream bench;
        bench << record::test::two_parameter_config(dir.path, "duration_s = 40\nspeed = 20\n", bench_extra).document;
        dir.write("bench.toml", bench.str());
        return dir.write("campaign.toml", "include = [\"bench.toml\"]\n" + body);
    }
};

std::string error_of(const std::string& path) {
    try {
        campaign::load_campaign(path);
    } catch (const config::ConfigError& e) {
        return e.what();
    }
    return "";
}

const std::string kDrift = R"(
[campaign]
seeds = [1, 2]
[acceptance]
max_ttd_s = 20
[[matrix]]
target = "baro.altitude_m"
type = "drift"
magnitudes = [3.0, 6.0]
start_s = [15]
for_s = 15
)";

}  // namespace

TEST_CASE("a campaign file expands into rows and seeds; its errors are at the matrix entry") {
    Files f;
    const auto c = campaign::load_campaign(f.campaign(kDrift));
    CHECK(c.rows.size() == 2);
    CHECK(c.seeds == std::vector<std::uint64_t>{1, 2});
    CHECK(c.duration_s == 40);
    CHECK(c.rows[1].magnitude == 6.0);
    CHECK(c.rows[0].acceptance.max_ttd_s == 20);
    CHECK(campaign::magnitude_label(c.rows[0], 3.0) == "rate=3.0");

    const auto bad_noise = f.campaign(
        "[campaign]\n[[matrix]]\ntarget = \"baro.altitude_m\"\ntype = \"noise\"\n"
        "magnitudes = [-1.0]\nstart_s = 5\n");
    CHECK(error_of(bad_noise) == bad_noise + ":3: a noise sigma is >= 0");
    const auto unknown = f.campaign(
        "[campaign]\n[[matrix]]\ntarget = \"baro.altitude_m\"\ntype = \"bias\"\n"
        "magnitudes = [1.0]\nstart_s = 5\nmagnitude = 3\n");
    CHECK(error_of(unknown).starts_with(unknown + ":8: unknown key 'magnitude'"));
    const auto no_sensor = f.campaign(
        "[campaign]\n[[matrix]]\ntarget = \"nose.wheel\"\ntype = \"bias\"\n"
        "magnitudes = [1.0]\nstart_s = 5\n");
    CHECK(error_of(no_sensor).starts_with(no_sensor + ":3: "));
    const auto p = f.campaign(
        "[campaign]\n[acceptance]\np_detect = 2\n[[matrix]]\ntarget = \"baro.altitude_m\"\n"
        "type = \"bias\"\nmagnitudes = [1.0]\nstart_s = 5\n");
    CHECK(error_of(p) == p + ":4: p_detect is a probability, 0..1");
    const auto search = f.campaign(
        "[campaign]\n[[search]]\ntarget = \"baro.altitude_m\"\ntype = \"bias\"\n"
        "from = 5\nto = 1\nresolution = 0.1\nstart_s = 5\n");
    CHECK(error_of(search) == search + ":3: a search needs from < to");
}

TEST_CASE("a SUT condition: the SSM's meaning, a raw bit or the value against a number; each mistake said") {
    using campaign::SutCondition;
    const auto value = campaign::parse_sut_condition(" value <= -2.5 ");
    REQUIRE(value);
    CHECK(value->kind == SutCondition::Kind::value);
    CHECK(value->op == SutCondition::Op::le);  // not read as '<'
    CHECK(value->text == "value <= -2.5");
    CHECK(campaign::holds(*value, {-2.5, 0, std::nullopt}, 0));
    CHECK_FALSE(campaign::holds(*value, {-2.4, 0, std::nullopt}, 0));

    const auto bit = campaign::parse_sut_condition("bit 12 == 1");
    REQUIRE(bit);
    CHECK(bit->bit == 12);
    CHECK(campaign::holds(*bit, {0, 1u << 11, std::nullopt}, 11));  // ARINC bit 12 is raw bit 11
    CHECK_FALSE(campaign::holds(*bit, {0, 1u << 12, std::nullopt}, 11));

    const auto ssm = campaign::parse_sut_condition("ssm != normal");
    REQUIRE(ssm);
    CHECK(campaign::holds(*ssm, {0, 0, a429::SsmMeaning::failure_warning}, 0));
    CHECK_FALSE(campaign::holds(*ssm, {0, 0, a429::SsmMeaning::normal}, 0));
    CHECK_FALSE(campaign::holds(*ssm, {0, 0, std::nullopt}, 0));  // no SSM known: no reaction
    CHECK(campaign::parse_sut_condition("ssm == ncd")->ssm == a429::SsmMeaning::no_computed_data);

    CHECK(campaign::parse_sut_condition("ssm > normal").error() == "an SSM is compared with == or !=");
    CHECK(campaign::parse_sut_condition("ssm == sideways").error().starts_with("'sideways' is no SSM meaning"));
    CHECK(campaign::parse_sut_condition("bit 3 == 2").error() == "a bit is == 0, == 1, != 0 or != 1");
    CHECK(campaign::parse_sut_condition("bit 40 == 1").error() == "'bit 40': bit N, N a bit number 0..32");
    CHECK(campaign::parse_sut_condition("value > x").error() == "'x' is no number");
    CHECK(campaign::parse_sut_condition("temperature > 3").error().starts_with("'temperature': a condition is"));
    CHECK(campaign::parse_sut_condition("value").error().starts_with("a condition is"));

    CHECK(campaign::sut_message_value(" 2.5\n") == 2.5);
    CHECK(campaign::sut_message_value("true") == 1.0);
    CHECK(campaign::sut_message_value(R"({"value": -3, "unit": "m"})") == -3.0);
    CHECK_FALSE(campaign::sut_message_value("alarm"));
    CHECK_FALSE(campaign::sut_message_value(R"({"value": "high"})"));
    CHECK_FALSE(campaign::sut_message_value(""));
}

TEST_CASE("[sut] names a parameter read from a bus the SUT writes; its errors are at its keys") {
    Files f;
    const std::string sut_bus = "\n[[bus]]\nname = \"sut-out\"\nkind = \"a429\"\npty = \"" + f.dir.path +
                                "/sut-out\"\nlabels = \"icd/sut.toml\"\n\n[[parameter]]\nname = \"sut_flag\"\n"
                                "source = { bus = \"sut-out\", label = \"203\", equipment = \"adc\" }\n";
    const std::string matrix =
        "[[matrix]]\ntarget = \"baro.altitude_m\"\ntype = \"bias\"\nmagnitudes = [1.0]\nstart_s = 5\n";
    const auto ok = f.campaign("[campaign]\n[sut]\nparameter = \"sut_flag\"\ncondition = \"ssm == ncd\"\n"
                               "window_s = 4\n" + matrix, sut_bus);
    const auto c = campaign::load_campaign(ok);
    REQUIRE(c.sut);
    CHECK(c.bench.parameters[c.sut->parameter].name == "sut_flag");
    CHECK(c.sut->condition.ssm == a429::SsmMeaning::no_computed_data);
    CHECK(c.sut->window_s == 4);
    CHECK_FALSE(campaign::load_campaign(f.campaign("[campaign]\n" + matrix, sut_bus)).sut);
    // The label file is relative to the bench file, also in a cell's configuration (a copy of the document).
    CHECK(config::find_bus(c.bench, "sut-out")->labels_file == f.dir.path + "/icd/sut.toml");
    CHECK(config::find_bus(campaign::cell_config(c, c.rows[0], 1.0, 1), "sut-out")->labels_file ==
          f.dir.path + "/icd/sut.toml");

    const auto sut = [&](const std::string& keys) {
        return f.campaign("[campaign]\n[sut]\n" + keys + "\n" + matrix, sut_bus);
    };
    const auto emulated = sut("parameter = \"pressure_altitude\"\ncondition = \"value > 0\"");
    CHECK(error_of(emulated) == emulated + ":4: 'pressure_altitude' comes from bus 'adc-429', which hilgate "
                                           "emulates: the SUT's output comes from a bus it writes");
    const auto unknown = sut("parameter = \"nose_wheel\"\ncondition = \"value > 0\"");
    CHECK(error_of(unknown) == unknown + ":4: no [[parameter]] 'nose_wheel' in the bench");
    const auto bit0 = sut("parameter = \"sut_flag\"\ncondition = \"bit 0 == 1\"");
    CHECK(error_of(bit0) == bit0 + ":5: ARINC-429 bits are numbered 1..32");
    const auto bad = sut("parameter = \"sut_flag\"\ncondition = \"ssm < normal\"");
    CHECK(error_of(bad) == bad + ":5: an SSM is compared with == or !=");
    const auto both = sut("parameter = \"sut_flag\"\ntopic = \"sut/alarm\"\ncondition = \"value > 0\"");
    CHECK(error_of(both) == both + ":3: [sut] names one of parameter (a bench parameter the SUT's bus feeds) or "
                                   "topic (MQTT)");
    const auto no_broker = sut("topic = \"sut/alarm\"\ncondition = \"value > 0\"");
    CHECK(error_of(no_broker) == no_broker + ":4: a SUT topic is read from the bench's broker: it needs [mqtt]");
    const auto no_condition = sut("parameter = \"sut_flag\"");
    CHECK(error_of(no_condition).starts_with(no_condition + ":3: [sut] needs 'condition'"));
}

TEST_CASE("an in-process cell detects what a live engine run of the same fault detects, within two ticks") {
    record::test::TempDir dir;
    const auto config = record::test::two_parameter_config(dir.path, "speed = 20\nduration_s = 40\n", R"(
[[fault]]
target = "baro.altitude_m"
type = "drift"
rate_per_s = 12.0
start_s = 15
end_s = 30
)");
    engine::RunOptions options;
    options.live_status = false;
    engine::Engine live(config, options);
    live.run();
    const auto live_summary = engine::summarise(live);
    REQUIRE(live_summary.faults.size() == 1);
    REQUIRE(live_summary.faults[0].detected_s);

    const auto cell = campaign::judge_config(config, "baro.altitude_m", 40);
    REQUIRE(cell.error.empty());
    REQUIRE(cell.detected_s);
    CHECK(std::abs(*cell.detected_s - *live_summary.faults[0].detected_s) <= 0.02 + 1e-9);
    CHECK(cell.parameter == live_summary.faults[0].parameter);
    CHECK(cell.false_alarms.size() == live_summary.false_alarms.size());
    CHECK(live_summary.passed());
    REQUIRE(cell.applied_s);
    CHECK(*cell.applied_s >= 15.0);
    CHECK(*cell.applied_s < 15.2);
}

TEST_CASE("a row whose acceptance cannot be met fails each cell with its message; JUnit and resume") {
    Files f;
    const auto c = campaign::load_campaign(f.campaign(R"(
[campaign]
seeds = [1, 2]
[[matrix]]
target = "baro.altitude_m"
type = "drift"
magnitudes = [12.0]
start_s = [15]
for_s = 15
acceptance = { max_ttd_s = 0.2 }
[[matrix]]
target = "baro.altitude_m"
type = "bias"
magnitudes = [400.0]
start_s = [15, 60]
)"));
    campaign::RunControl control;
    control.jobs = 2;
    std::map<std::string, campaign::CellResult> journal;
    control.on_cell = [&](const campaign::CellRecord& r) {
        journal[r.id] = campaign::cell_result_from_json(campaign::cell_result_json(r.result));
    };
    const auto r = campaign::run_campaign(c, control);
    REQUIRE(r.rows.size() == 3);
    CHECK_FALSE(r.rows[0].passed);
    CHECK(r.rows[0].p_detect == 0.0);
    CHECK(r.rows[1].passed);
    CHECK(r.rows[1].p_detect == 1.0);
    CHECK(r.exit_code() == 1);
    REQUIRE(r.cells.size() == 6);
    CHECK(r.cells[0].verdict == campaign::Verdict::failure);
    CHECK(r.cells[0].message.starts_with("late: detected "));
    CHECK(r.cells[0].message.ends_with(" s after the injection, allowed 0.2 s"));
    CHECK(r.cells[0].classname == "baro_altitude.drift");
    CHECK(r.cells[0].name == "rate=12.0 start=15.0 seed=1");
    CHECK(r.cells[4].verdict == campaign::Verdict::skipped);  // starts at 60 s, after the 40-s run
    CHECK(journal.size() == 4);

    const auto xml = campaign::junit_xml(c, r);
    CHECK(
        xml.find("<testsuite name=\"baro_altitude\" tests=\"6\" failures=\"2\" errors=\"0\" skipped=\"2\"") !=
        std::string::npos);
    CHECK(xml.find("<failure message=\"late: detected ") != std::string::npos);
    CHECK(xml.find("<skipped message=\"starts at 60.0 s, after the run ends at 40.0 s\"/>") !=
          std::string::npos);

    // Resumed: nothing is judged again, and the verdicts are the same.
    campaign::RunControl again;
    again.resumed = journal;
    std::size_t judged = 0;
    again.on_cell = [&](const campaign::CellRecord&) { ++judged; };
    const auto r2 = campaign::run_campaign(c, again);
    CHECK(judged == 0);
    CHECK(r2.rows[0].passed == r.rows[0].passed);
    CHECK(r2.rows[1].ttd_s == r.rows[1].ttd_s);
}

TEST_CASE("the minimum-detectable search lands within its resolution on the threshold the gate and sigma give") {
    record::test::TempDir dir;
    // A barometric altimeter with (almost) nothing but the 1-ft quantisation of its ARINC-429 label as error,
    // on the ground: its altitude is constant, so is its quantisation error e0 (|e0| <= LSB / 2). A bias b is
    // rejected on every sample once |b + e0| > k sigma, and confirmed 0.5 s later: the threshold is
    // k sigma - e0, with sigma the reference's (the white noise and LSB^2 / 12).
    dir.write("bench.toml", R"([bench]
name = "threshold"
duration_s = 40
speed = 20
[truth]
source = "profile"
[[truth.segment]]
kind = "taxi"
duration_s = 60
speed_mps = 5
[[bus]]
name = "adc-429"
kind = "a429"
pty = ")" + dir.path + R"(/a429-adc"
framing = "cobs"
emulate = true
[[sensor]]
name = "baro"
type = "baro_altimeter"
bias_sigma_m = 0
sigma_h0_m = 0.01
sigma_a_m_per_km = 0
sigma_b_m_per_km2 = 0
markov_sigma_m = 0
[[parameter]]
name = "baro_altitude"
model = "baro.altitude_m"
source = { bus = "adc-429", label = "204", equipment = "adc" }
)");
    const auto path = dir.write("campaign.toml", R"(include = ["bench.toml"]
[campaign]
seeds = [1, 2]
[[search]]
target = "baro.altitude_m"
type = "bias"
from = 0.02
to = 2.0
resolution = 0.01
within_s = 5
start_s = 10
for_s = 10
)");
    const auto c = campaign::load_campaign(path);
    campaign::RunControl control;
    control.jobs = 1;
    const auto r = campaign::run_campaign(c, control);
    REQUIRE(r.searches.size() == 1);
    const auto& s = r.searches[0];
    REQUIRE(s.min_detectable);
    const double lsb = 0.3048, k = 5.0, sigma = std::sqrt(0.01 * 0.01 + lsb * lsb / 12);
    const double noise = 3 * 0.01;  // three sigma of the white noise moves the edge a little per seed
    MESSAGE("minimum detectable " << *s.min_detectable << " m in [" << s.lower << ", " << s.upper
                                  << "], k sigma = " << k * sigma << " m");
    CHECK(*s.min_detectable > k * sigma - lsb / 2 - noise - 0.01);
    CHECK(*s.min_detectable < k * sigma + lsb / 2 + noise + 0.01);
    CHECK(s.upper - s.lower <= 0.01 + 1e-9);
    // Monotonic around it: every probe below the interval was missed, every one at or above it detected.
    for (const auto& p : s.probes) {
        if (p.magnitude <= s.lower) CHECK(p.p_detect < 1.0);
        if (p.magnitude >= s.upper) CHECK(p.p_detect == 1.0);
    }
}
