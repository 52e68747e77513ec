// [truth], [[sensor]], [[fault]] parsing: plain structs from TOML, every error at file:line.
#include <doctest/doctest.h>

#include <toml++/toml.h>
#include <filesystem>
#include <string>

#include "bridge/config/model_config.hpp"
#include "bridge/config/toml_reader.hpp"

using namespace hilgate;
using hilgate::config::ConfigError;

namespace {
config::ModelConfig parse(std::string_view text) {
    return config::parse_model_config(toml::parse(text, std::string_view("cfg.toml")), "cfg.toml");
}
std::string error_of(std::string_view text) {
    try {
        parse(text);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "no error";
}
}  // namespace

TEST_CASE("every example configuration parses and builds") {
    for (const auto& entry :
         std::filesystem::directory_iterator(std::string(HILGATE_SOURCE_DIR) + "/examples")) {
        const std::string name = entry.path().filename().string();
        if (!name.starts_with("sim-")) continue;
        INFO(name);
        const auto root = config::load_with_includes(entry.path().string());
        const auto cfg = config::parse_model_config(root, entry.path().string());
        CHECK(!cfg.sensors.empty());
        auto truth = config::build_truth(cfg.truth);
        CHECK(truth->duration_s() > 0.0);
        for (const auto& s : cfg.sensors) CHECK(config::build_sensor(s, 0) != nullptr);
    }
}

TEST_CASE("truth: profile keys, segments (a level turn by heading change), csv path against the config") {
    const auto cfg = parse(R"(
[truth]
wind_speed_mps = 12
start_heading_deg = 90
[[truth.segment]]
kind = "cruise"
duration_s = 30
speed_mps = 100
[[truth.segment]]
kind = "level_turn"
heading_change_deg = 90
bank_deg = 30
speed_mps = 100
)");
    CHECK(cfg.truth.profile.wind_speed_mps == 12.0);
    REQUIRE(cfg.truth.segments.size() == 2);
    CHECK(cfg.truth.segments[1].duration_s ==
          doctest::Approx(90.0 / (9.80665 * std::tan(30 * M_PI / 180) / 100 * 180 / M_PI)));
    const auto csv = config::parse_model_config(
        toml::parse("[truth]\nsource = \"csv\"\nfile = \"f.csv\"\n", std::string_view("/a/b/c.toml")),
        "/a/b/c.toml");
    CHECK(csv.truth.file == "/a/b/f.csv");
    CHECK(error_of("[truth]\nwind = 3\n").starts_with("cfg.toml:2: unknown key 'wind' in [truth] (known: source, file, segment, start_lat_deg"));
    CHECK(error_of("[truth]\nsource = \"radar\"\n").starts_with("cfg.toml:2: [truth] source is"));
    CHECK(error_of("[[truth.segment]]\nkind = \"hover\"\nduration_s = 3\n")
              .starts_with("cfg.toml:2: unknown segment kind 'hover'"));
}

TEST_CASE("sensors: parameters as keys, unknown ones at their line, duplicate names, seeds") {
    const auto cfg = parse(R"(
[[sensor]]
name = "baro"
type = "baro_altimeter"
seed = 5
rate_hz = 20
sigma_h0_m = 4

[[sensor]]
name = "radalt"
type = "radio_altimeter"
)");
    REQUIRE(cfg.sensors.size() == 2);
    CHECK(cfg.sensors[0].params.at("sigma_h0_m") == 4.0);
    CHECK(cfg.sensors[0].rate_hz == 20.0);
    CHECK(cfg.sensors[0].seed_given);
    CHECK(config::sensor_seed(cfg.sensors[0], 1) != config::sensor_seed(cfg.sensors[0], 2));
    CHECK(config::sensor_seed(cfg.sensors[1], 1) != config::sensor_seed(cfg.sensors[0], 1));
    CHECK(error_of("[[sensor]]\nname = \"b\"\ntype = \"baro_altimeter\"\nsigma = 3\n")
              .starts_with("cfg.toml:4: unknown key 'sigma' for sensor type 'baro_altimeter'"));
    CHECK(error_of("[[sensor]]\nname = \"b\"\ntype = \"sextant\"\n")
              .starts_with("cfg.toml:3: unknown sensor type 'sextant'"));
    CHECK(error_of("[[sensor]]\nname = \"Baro\"\ntype = \"baro_altimeter\"\n")
              .starts_with("cfg.toml:2: sensor names are snake_case"));
    CHECK(error_of("[[sensor]]\nname = \"b\"\ntype = \"baro_altimeter\"\n[[sensor]]\nname = \"b\"\ntype = "
                   "\"gnss\"\n")
              .find("already defined at cfg.toml:1") != std::string::npos);
    CHECK(error_of("[[sensor]]\nname = \"b\"\ntype = \"baro_altimeter\"\nsigma_h0_m = \"x\"\n") ==
          "cfg.toml:4: 'sigma_h0_m' is a number");
}

TEST_CASE("faults: value faults with schedules and triggers, bus faults, errors at their line") {
    const auto cfg = parse(R"(
[[sensor]]
name = "baro"
type = "baro_altimeter"

[[fault]]
target = "baro.altitude_m"
type = "drift"
rate_per_s = 0.5
start_s = 10
end_s = 20
ramp_s = 2
when = "truth.height_above_terrain_m <= 300"

[[fault]]
target = "adc_bus.203"
type = "ssm"
ssm = 0
event = "fail_adc"

[[fault]]
target = "display.speed"
type = "spike"
value = 5
times_s = [3, 1]
)");
    REQUIRE(cfg.faults.size() == 2);
    const auto& f = cfg.faults[0];
    CHECK(f.sensor == "baro");
    CHECK(f.output == "altitude_m");
    CHECK(f.spec.type == models::FaultType::drift);
    CHECK(f.spec.rate_per_s == 0.5);
    CHECK(f.spec.schedule.ramp_s == 2.0);
    CHECK(f.spec.trigger.kind == models::Trigger::Kind::condition);
    CHECK(f.spec.trigger.value_name == "truth.height_above_terrain_m");
    CHECK(f.spec.trigger.compare == models::Compare::less_equal);
    CHECK(f.spec.trigger.threshold == 300.0);
    CHECK(cfg.faults[1].sensor.empty());  // not a sensor: left to the bridge
    CHECK(cfg.faults[1].spec.times_s == std::vector<double>{1.0, 3.0});
    REQUIRE(cfg.bus_faults.size() == 1);
    CHECK(std::get<models::SsmForcing>(cfg.bus_faults[0].fault.kind).ssm == 0);
    CHECK(cfg.bus_faults[0].fault.activation.trigger().event == "fail_adc");

    const std::string sensor = "[[sensor]]\nname = \"baro\"\ntype = \"baro_altimeter\"\n";
    CHECK(error_of(sensor + "[[fault]]\ntarget = \"baro.height\"\ntype = \"bias\"\nvalue = 1\n")
              .starts_with("cfg.toml:5: sensor 'baro' has no output 'height' (altitude_m)"));
    CHECK(error_of(sensor + "[[fault]]\ntarget = \"baro.altitude_m\"\ntype = \"bias\"\n")
              .starts_with("cfg.toml:4: a 'bias' fault needs 'value'"));
    CHECK(error_of(
              sensor +
              "[[fault]]\ntarget = \"baro.altitude_m\"\ntype = \"bias\"\nvalue = 1\nwhen = \"height ~ 3\"\n")
              .starts_with("cfg.toml:8: a condition reads"));
    CHECK(error_of(sensor +
                   "[[fault]]\ntarget = \"baro.altitude_m\"\ntype = \"bias\"\nvalue = 1\nprobability = 1\n")
              .starts_with("cfg.toml:8: unknown key 'probability' for a 'bias' fault"));
    CHECK(error_of(sensor + "[[fault]]\ntarget = \"x\"\ntype = \"melt\"\n")
              .starts_with("cfg.toml:6: unknown fault type 'melt'"));
    CHECK(error_of(sensor + "[[fault]]\ntarget = \"x\"\ntype = \"ssm\"\nssm = 4\n")
              .starts_with("cfg.toml:7: ssm is a 2-bit code"));
    CHECK(error_of(
              sensor +
              "[[fault]]\ntarget = \"baro.altitude_m\"\ntype = \"bias\"\nvalue = 1\nstart_s = 5\nend_s = 4\n")
              .starts_with("cfg.toml:9: end_s must be after start_s"));
}
