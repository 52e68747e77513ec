#pragma once
// [[stimulus]]: bench equipment that hilgate commands from the truth (a pitot-static test set, a rate table)
// on a worker thread of its own. Its profile says how to talk to it; each quantity's set-point is a truth
// quantity, its readback becomes the truth the models see, and the parameters it feeds pause their validation
// while it is not at its set-point.
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "bridge/stimulus/profile.hpp"
#include "bridge/stimulus/settle.hpp"

namespace hilgate::config {

struct ParameterConfig;

struct StimulusQuantityConfig {
    std::size_t profile_index = 0;  // into StimulusConfig::profile.quantities
    std::string setpoint;           // the truth quantity it follows ("pressure_altitude_m", no "truth." prefix)
    double rate = 0;                // slew rate sent at start, in the profile's rate unit (0: none)
    bool readback_is_truth = true;  // the measured value replaces the truth quantity for the models
    stimulus::SettleSettings settle;
    std::vector<std::size_t> feeds;  // parameters whose validation waits while it is not settled
};

struct StimulusConfig {
    std::string name;
    stimulus::Profile profile;
    std::string host;  // TCP (raw SCPI socket) ...
    int port = 0;
    std::string serial;  // ... or a serial port / pty
    int baud = 9600;
    std::string frame = "8N1";
    int slave = 1;  // Modbus profiles: the unit id (1..247)
    double rate_hz = 10;          // set-points per second
    double reconnect_max_s = 5;   // backoff doubles from 0.25 s up to this
    bool verify = true;           // read the set-point back and check the error queue after each command
    std::vector<StimulusQuantityConfig> quantities;  // the profile's quantities this bench commands
    std::string file;
    int line = 0;
};

// Errors are ConfigErrors at the key; `feeds` names parameters.
std::vector<StimulusConfig> parse_stimuli(const toml::table& document, const std::vector<ParameterConfig>& parameters);

}  // namespace hilgate::config
