#pragma once
// The model sections of a configuration: [truth], [[sensor]], [[fault]]. Parsed from a toml::table into plain
// structs (every error a ConfigError `file:line: message`, unknown keys included), then built into objects.
//
//   [truth]    source = "profile" (default; the demo flight unless [[truth.segment]]s are given) | "csv"
//              file = "flight.csv" (csv, relative to the config file), and the ProfileSettings keys
//              (start_lat_deg, wind_speed_mps, qnh_pa, ...). [[truth.segment]]: kind, duration_s, speed_mps,
//              vertical_speed_mps, turn_rate_degps, transition_s; a level_turn may give heading_change_deg
//              and bank_deg instead of duration_s and turn_rate_degps.
//   [[sensor]] name (snake_case, unique), type (see `hilgate help simulate`), seed, rate_hz, and the type's
//              parameters as keys.
//   [[fault]]  target = "<sensor>.<output>" (or any republished parameter / bus target), type, the type's
//              keys (value, rate_per_s, delay_s, probability, times_s, on_s, off_s, frequency_hz, phase_deg),
//              schedule start_s, end_s, ramp_s, repeat_s, and a trigger: when = "truth.height_m < 300"
//              (condition) or event = "gear_up"; none = a time trigger. Bus-level types: ssm (ssm = 0..3),
//              parity (probability), rate (factor), frame_drop (probability), frame_delay (delay_s),
//              modbus_exception (code).
#include <toml++/toml.h>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bridge/config/config_error.hpp"
#include "models/faults/bus_faults.hpp"
#include "models/faults/fault.hpp"
#include "models/sensors/sensor_model.hpp"
#include "models/truth/flight_profile.hpp"

namespace hilgate::config {

struct TruthConfig {
    enum class Source { profile, csv };
    Source source = Source::profile;
    std::string file;  // csv: the path resolved against the config file's folder
    models::ProfileSettings profile;
    std::vector<models::Segment> segments;  // empty: the demo flight's segments
    std::string config_file;
    int line = 0;
};

struct SensorConfig {
    std::string name;
    std::string type;
    std::uint64_t seed = 0;
    bool seed_given = false;
    double rate_hz = 0.0;   // 0: every step of the run
    models::Params params;  // as given (defaults are filled by the model)
    std::string file;
    int line = 0;
};

struct FaultConfig {
    std::string target;  // "<sensor>.<output>" or another parameter name
    std::string sensor;  // set when target names a configured sensor
    std::string output;
    models::FaultSpec spec;
    std::string file;
    int line = 0;
};

struct BusFaultConfig {
    models::BusFault fault;
    std::string file;
    int line = 0;
};

struct ModelConfig {
    TruthConfig truth;
    std::vector<SensorConfig> sensors;
    std::vector<FaultConfig> faults;
    std::vector<BusFaultConfig> bus_faults;
    const SensorConfig* find_sensor(std::string_view name) const;
};

// Reads [truth], [[sensor]] and [[fault]] from `root` (other top-level keys are left to the caller). `file`
// names the configuration for errors on nodes without a source and for resolving the CSV path.
ModelConfig parse_model_config(const toml::table& root, const std::string& file);

// The seed a sensor's model gets: its own `seed` (or one derived from its name) mixed with the run seed.
std::uint64_t sensor_seed(const SensorConfig& sensor, std::uint64_t run_seed);
std::unique_ptr<models::TruthSource> build_truth(const TruthConfig& truth);
std::unique_ptr<models::SensorModel> build_sensor(const SensorConfig& sensor, std::uint64_t run_seed);
models::Fault build_fault(const FaultConfig& fault);

}  // namespace hilgate::config
