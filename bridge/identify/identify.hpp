#pragma once
// One sensor output identified from its samples and its truth: dynamics, error model, Allan deviation and
// the grades, as a plain struct; to_json gives the `hilgate identify --json` contract, model_toml the
// [[sensor]] block in the bench's own keys.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bridge/identify/allan.hpp"
#include "bridge/identify/channel_keys.hpp"
#include "bridge/identify/dynamics.hpp"
#include "bridge/identify/errors.hpp"
#include "bridge/identify/grading.hpp"
#include "models/sensors/sensor_model.hpp"

namespace hilgate::identify {

struct ChannelSpec {
    std::string sensor, output, unit;
    std::string type;                          // sensor type when known ("" for a plain series)
    const ChannelKeys* keys = nullptr;         // the bench's keys for this output, when the type models it
    std::optional<models::Params> configured;  // the configured parameters (defaults filled), when known
    int order = 0;                             // 0: chosen from the data
    bool raw = false;                          // Allan deviation of the raw output instead of the error
};

struct Series {
    double ts = 0;  // uniform sample interval
    std::vector<double> truth, y;
};

struct OutputReport {
    ChannelSpec spec;
    double ts = 0;
    std::size_t samples = 0;
    Dynamics dynamics;
    ErrorModel errors;
    std::vector<AllanPoint> allan;
    AllanTerms terms;
    std::vector<Grade> grades;
    std::vector<std::string> warnings;
    std::vector<double> model;     // the identified link's response to the truth (plots)
    std::vector<double> measured;  // the output (plots)
};

// Throws std::invalid_argument (a usage error: exit 2) for a constant signal or too few samples.
OutputReport identify_output(const ChannelSpec& spec, const Series& series);

nlohmann::json to_json(const OutputReport& r);

// A [[sensor]] block: the configured keys, with the identified values in place of theirs.
std::string model_toml(const std::string& sensor, const std::string& type, const models::Params& given,
                       const std::vector<OutputReport>& reports);

}  // namespace hilgate::identify
