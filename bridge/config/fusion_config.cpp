#include "bridge/config/fusion_config.hpp"

#include <array>
#include <string_view>
#include <utility>

#include "bridge/config/bridge_config.hpp"
#include "bridge/config/toml_reader.hpp"

namespace hilgate::config {

namespace {

struct Setting {
    std::string_view key;
    double* value;
};

std::size_t parameter_index(const toml::table& t, std::string_view role, const std::vector<ParameterConfig>& ps) {
    const auto name = require<std::string>(t, role, "a [[fusion]] of this type");
    for (std::size_t i = 0; i < ps.size(); ++i)
        if (ps[i].name == name) return i;
    fail_at(*t.get(role), "no [[parameter]] named '" + name + "'");
}

void read_settings(const toml::table& t, std::initializer_list<Setting> settings) {
    for (const auto& s : settings) {
        *s.value = get<double>(t, s.key).value_or(*s.value);
        if (!(*s.value > 0)) fail_at(*t.get(s.key), std::string(s.key) + " must be positive");
    }
}

FusionConfig parse_fusion(const toml::table& t, const std::vector<ParameterConfig>& ps) {
    FusionConfig f;
    f.file = source_file(t);
    f.line = source_line(t);
    const auto type = require<std::string>(t, "type", "a [[fusion]] entry");
    if (type == "altitude") {
        f.kind = FusionKind::altitude;
        check_table_keys(t, {"fusion.altitude"});
        f.inputs = {parameter_index(t, "baro", ps), parameter_index(t, "radio", ps)};
        f.max_age_s = 0.5;  // altimeters talk at 10-50 Hz, and a climb outruns an old sample quickly
        auto& a = f.altitude;
        read_settings(t, {{"max_age_s", &f.max_age_s},
                          {"max_radio_height_m", &a.max_radio_height_m},
                          {"bias_random_walk_mps", &a.bias_random_walk_mps},
                          {"initial_bias_sigma_m", &a.initial_bias_sigma_m},
                          {"baro_noise_sigma_m", &a.baro_noise_sigma_m},
                          {"radio_sigma_m", &a.radio_sigma_m},
                          {"radio_sigma_percent", &a.radio_sigma_percent}});
    } else if (type == "ins_gnss") {
        f.kind = FusionKind::ins_gnss;
        check_table_keys(t, {"fusion.ins_gnss"});
        f.inputs = {parameter_index(t, "ins_latitude", ps), parameter_index(t, "ins_longitude", ps),
                    parameter_index(t, "gnss_latitude", ps), parameter_index(t, "gnss_longitude", ps)};
        auto& g = f.ins_gnss;
        read_settings(t, {{"max_age_s", &f.max_age_s},
                          {"update_interval_s", &f.update_interval_s},
                          {"gnss_position_sigma_m", &g.gnss_position_sigma_m},
                          {"accel_noise_mps2", &g.accel_noise_mps2},
                          {"gyro_noise_radps", &g.gyro_noise_radps},
                          {"azimuth_noise_radps", &g.azimuth_noise_radps},
                          {"initial_position_sigma_m", &g.initial_position_sigma_m},
                          {"initial_velocity_sigma_mps", &g.initial_velocity_sigma_mps},
                          {"initial_tilt_sigma_rad", &g.initial_tilt_sigma_rad},
                          {"initial_azimuth_sigma_rad", &g.initial_azimuth_sigma_rad}});
    } else {
        fail_at(*t.get("type"), "fusion type '" + type + "' is not altitude (baro + radio) or ins_gnss");
    }
    return f;
}

}  // namespace

std::vector<FusionConfig> parse_fusions(const toml::table& document, const std::vector<ParameterConfig>& ps) {
    std::vector<FusionConfig> out;
    const toml::node* node = document.get("fusion");
    if (!node) return out;
    if (!node->is_array_of_tables()) fail_at(*node, "'fusion' must be [[fusion]] tables");
    for (const auto& entry : *node->as_array()) out.push_back(parse_fusion(*entry.as_table(), ps));
    // Each parameter is the input of one fusion in one role: its substitute must have one source.
    std::vector<const FusionConfig*> owner(ps.size(), nullptr);
    for (const auto& f : out)
        for (const std::size_t p : f.inputs) {
            if (owner[p] == &f)
                throw ConfigError(f.file, f.line, "parameter '" + ps[p].name + "' has two roles in this fusion");
            if (owner[p])
                throw ConfigError(f.file, f.line,
                                  "parameter '" + ps[p].name + "' is already in the fusion at " + owner[p]->file + ":" +
                                      std::to_string(owner[p]->line));
            owner[p] = &f;
        }
    return out;
}

}  // namespace hilgate::config
