#pragma once
// The truth source and the named sensor models of a configuration.
#include <memory>
#include <string>
#include <vector>

#include "models/sensors/sensor_model.hpp"
#include "models/truth/truth_state.hpp"

namespace hilgate::engine {

struct NamedSensor {
    std::string name;
    std::string type;
    std::unique_ptr<models::SensorModel> model;
    double rate_hz = 0;  // 0: every model tick
};

struct ModelSet {
    std::unique_ptr<models::TruthSource> truth;
    std::vector<NamedSensor> sensors;
    models::TruthState state;  // the latest truth

    // "<sensor>.<output>" -> model and output index; empty when there is none.
    std::pair<models::SensorModel*, std::size_t> find(std::string_view key) const;
    std::string known_outputs() const;  // for error messages
};

}  // namespace hilgate::engine
