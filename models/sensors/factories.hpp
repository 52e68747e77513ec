#pragma once
// Internal: one type descriptor per sensor model, collected by the registry.
#include "models/sensors/sensor_model.hpp"

namespace hilgate::models::detail {

const SensorTypeInfo& ins_type();
const SensorTypeInfo& heading_type();
const SensorTypeInfo& air_data_type();
const SensorTypeInfo& doppler_type();
const SensorTypeInfo& short_range_nav_type();
const SensorTypeInfo& hyperbolic_nav_type();
const SensorTypeInfo& radar_type();
const SensorTypeInfo& inter_aircraft_type();
const SensorTypeInfo& astro_compass_type();
const SensorTypeInfo& astro_orientator_type();
const SensorTypeInfo& gnss_type();
const SensorTypeInfo& baro_altimeter_type();
const SensorTypeInfo& radio_altimeter_type();

}  // namespace hilgate::models::detail
