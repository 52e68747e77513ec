#include <array>
#include <stdexcept>
#include <string>

#include "models/sensors/factories.hpp"
#include "models/sensors/sensor_model.hpp"

namespace hilgate::models {

std::size_t SensorModel::output_index(std::string_view name) const {
    const auto& outs = outputs();
    for (std::size_t i = 0; i < outs.size(); ++i)
        if (outs[i].name == name) return i;
    return outs.size();
}

std::span<const SensorTypeInfo> sensor_types() {
    using namespace detail;
    static const std::array kTypes{
        ins_type(),
        heading_type(),
        air_data_type(),
        doppler_type(),
        short_range_nav_type(),
        hyperbolic_nav_type(),
        radar_type(),
        inter_aircraft_type(),
        astro_compass_type(),
        astro_orientator_type(),
        gnss_type(),
        baro_altimeter_type(),
        radio_altimeter_type(),
    };
    return kTypes;
}

const SensorTypeInfo* find_sensor_type(std::string_view type) {
    for (const auto& t : sensor_types())
        if (t.type == type) return &t;
    return nullptr;
}

Params resolve_params(const SensorTypeInfo& info, const Params& params) {
    Params out;
    for (const auto& p : info.params) out.emplace(std::string(p.name), p.default_value);
    for (const auto& [name, value] : params) {
        auto it = out.find(name);
        if (it == out.end()) {
            std::string known;
            for (const auto& p : info.params) known += (known.empty() ? "" : ", ") + std::string(p.name);
            throw std::invalid_argument("unknown parameter '" + name + "' for sensor type '" +
                                        std::string(info.type) + "' (known: " + known + ")");
        }
        it->second = value;
    }
    return out;
}

std::unique_ptr<SensorModel> make_sensor(std::string_view type, const Params& params, std::uint64_t seed) {
    const SensorTypeInfo* info = find_sensor_type(type);
    if (!info) {
        std::string known;
        for (const auto& t : sensor_types()) known += (known.empty() ? "" : ", ") + std::string(t.type);
        throw std::invalid_argument("unknown sensor type '" + std::string(type) + "' (one of: " + known +
                                    ")");
    }
    return info->make(resolve_params(*info, params), seed);
}

}  // namespace hilgate::models
