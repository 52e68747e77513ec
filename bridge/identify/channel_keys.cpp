#include "bridge/identify/channel_keys.hpp"

#include <array>

namespace hilgate::identify {

const ChannelKeys* find_channel_keys(std::string_view type, std::string_view output) {
    // clang-format off
    static constexpr std::array kKeys{
        ChannelKeys{"air_data", "pressure_altitude_m", "pressure_altitude_m", 2, "", "altitude_omega_radps",
                    "altitude_zeta", "altitude_noise_sigma_m", "", "", "altitude_bias_sigma_m", "", "", -1, 1},
        ChannelKeys{"air_data", "cas_mps", "cas_mps", 2, "", "cas_omega_radps", "cas_zeta", "cas_noise_sigma_mps",
                    "", "", "cas_bias_sigma_mps", "", "", -1, 1},
        ChannelKeys{"baro_altimeter", "altitude_m", "pressure_altitude_m", 1, "time_constant_s", "", "", "",
                    "markov_sigma_m", "markov_tau_s", "bias_sigma_m", "", "", 2, 0.001},
        ChannelKeys{"radio_altimeter", "height_m", "height_above_terrain_m", 1, "time_constant_s", "", "",
                    "noise_sigma_m", "", "", "bias_sigma_m", "bias_percent", "noise_percent", 1, 1},
        ChannelKeys{"doppler", "ground_speed_mps", "ground_speed_mps", 1, "ground_speed_time_constant_s", "", "",
                    "", "ground_speed_markov_sigma_mps", "ground_speed_markov_tau_s", "",
                    "ground_speed_bias_percent", "ground_speed_noise_percent", 1, 1},
        ChannelKeys{"doppler", "drift_angle_deg", "drift_angle_deg", 1, "drift_time_constant_s", "", "",
                    "drift_noise_sigma_deg", "drift_markov_sigma_deg", "drift_markov_tau_s", "drift_bias_sigma_deg",
                    "", "", -1, 1},
        ChannelKeys{"short_range_nav", "range_m", "", 1, "time_constant_s", "", "", "range_noise_sigma_m", "", "",
                    "range_bias_sigma_m", "", "", -1, 1},
        ChannelKeys{"short_range_nav", "azimuth_deg", "", 1, "time_constant_s", "", "", "azimuth_noise_sigma_deg",
                    "", "", "azimuth_bias_sigma_deg", "", "", -1, 1},
        ChannelKeys{"inter_aircraft", "slant_range_m", "", 1, "time_constant_s", "", "", "", "", "",
                    "", "range_bias_percent", "range_noise_percent", 1, 1},
        ChannelKeys{"inter_aircraft", "sight_course_angle_deg", "", 1, "time_constant_s", "", "",
                    "angle_noise_sigma_deg", "", "", "angle_bias_sigma_deg", "", "", -1, 1},
    };
    // clang-format on
    for (const auto& k : kKeys)
        if (k.type == type && k.output == output) return &k;
    return nullptr;
}

}  // namespace hilgate::identify
