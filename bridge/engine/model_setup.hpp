#pragma once
// Builds the truth source, the sensor models and the fault campaign of a configuration.
#include <memory>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/campaign.hpp"
#include "bridge/engine/model_set.hpp"

namespace hilgate::engine {

struct ModelSetup {
    ModelSet models;
    std::unique_ptr<Campaign> campaign;
};

ModelSetup build_models(const config::BridgeConfig& config);

}  // namespace hilgate::engine
