#pragma once
// [[fusion]]: integrated processing that gives a FAILED parameter a substitute computed from the other, healthy
// sensors - the baro + radio altimeter blend (seed 3.10/3.11) and the INS + GNSS filter (seed 3.1/3.9) - which
// the bridge republishes before it falls back to the reference model.
#include <cstddef>
#include <cstdint>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "models/processing/altitude_blender.hpp"
#include "models/processing/ins_gnss_filter.hpp"

namespace hilgate::config {

struct ParameterConfig;

enum class FusionKind : std::uint8_t { altitude, ins_gnss };

// The roles of a fusion's input parameters, as indices into FusionConfig::inputs.
enum AltitudeRole : std::size_t { kBaro, kRadio };
enum InsGnssRole : std::size_t { kInsLatitude, kInsLongitude, kGnssLatitude, kGnssLongitude };

struct FusionConfig {
    FusionKind kind = FusionKind::altitude;
    std::vector<std::size_t> inputs;  // parameter index per role
    models::AltitudeBlenderSettings altitude;
    models::InsGnssFilterSettings ins_gnss;
    double max_age_s = 2.0;          // an input sample older than this (run seconds) is not used; altitude: 0.5
    double update_interval_s = 1.0;  // ins_gnss: at most one filter update per interval (a GNSS fix rate)
    std::string file;
    int line = 0;
};

// Parameters are named by `name`; each may be an input of one fusion only. Errors are ConfigErrors at the key.
std::vector<FusionConfig> parse_fusions(const toml::table& document, const std::vector<ParameterConfig>& parameters);

}  // namespace hilgate::config
