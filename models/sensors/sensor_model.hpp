#pragma once
// The common interface of the seed's sensor models. One parameter set gives two things: the reference (the
// expected output for the truth, including the deterministic dynamics of the sensor, with the standard
// deviation of all its error terms) and the realisation (the stepped output with every error term, what
// emulated sensors emit). Outputs are SI, angles in degrees.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "models/truth/truth_state.hpp"

namespace hilgate::models {

struct OutputInfo {
    std::string name;  // stable snake_case, unit in the name where useful (`altitude_m`)
    std::string unit;
};

struct Reference {
    double expected = 0.0;
    double sigma = 0.0;
};

class SensorModel {
  public:
    virtual ~SensorModel() = default;
    virtual const std::vector<OutputInfo>& outputs() const = 0;
    // Advances both the reference and the realisation to truth.t_s; dt_s is the time since the previous step.
    virtual void step(const TruthState& truth, double dt_s) = 0;
    virtual Reference reference(std::size_t output) const = 0;
    virtual double realisation(std::size_t output) const = 0;
    // False while the output has no valid value (beacon out of range, star below the horizon, < 4
    // satellites).
    virtual bool available(std::size_t /*output*/) const { return true; }
    // Index of an output by name, or outputs().size() when there is none.
    std::size_t output_index(std::string_view name) const;
};

using Params = std::map<std::string, double, std::less<>>;

struct ParamInfo {
    std::string_view name;
    double default_value;
    std::string_view doc;  // one line, with the unit
};

struct SensorTypeInfo {
    std::string_view type;
    std::string_view summary;  // one line: what the model is (seed section)
    std::span<const ParamInfo> params;
    std::unique_ptr<SensorModel> (*make)(const Params& resolved, std::uint64_t seed);
};

// Every sensor type with its parameters, defaults and one-line docs (help, config checking).
std::span<const SensorTypeInfo> sensor_types();
const SensorTypeInfo* find_sensor_type(std::string_view type);
// Builds a model; missing parameters take their defaults. Throws std::invalid_argument naming an unknown type
// or parameter.
std::unique_ptr<SensorModel> make_sensor(std::string_view type, const Params& params, std::uint64_t seed);
// The parameter set with defaults filled in; throws std::invalid_argument for an unknown parameter.
Params resolve_params(const SensorTypeInfo& info, const Params& params);

}  // namespace hilgate::models
