#pragma once
// The series identify works on, from a `hilgate simulate` CSV, a plain CSV t_s,value[,truth] or a record
// (RUN.db, whose truth is rebuilt from the configuration it keeps). Bad input throws std::invalid_argument
// with a message for the user (exit 2).
#include <string>
#include <vector>

#include "bridge/identify/identify.hpp"

namespace hilgate::identify {

struct InputOptions {
    std::string path;
    std::string sensor;
    std::string output;        // "" = every output of the sensor
    std::string column;        // plain CSV / override: the measured column
    std::string truth_column;  // override: the truth column
    std::string config;        // the bench configuration (sensor type and its configured parameters)
    std::string type;          // the sensor type when there is no configuration
    int order = 0;
    bool raw = false;
};

struct Channel {
    ChannelSpec spec;
    Series series;
};

struct LoadedInput {
    std::string type;
    models::Params given;  // the [[sensor]]'s keys as configured
    std::vector<Channel> channels;
    std::vector<std::string> warnings;
};

LoadedInput load_input(const InputOptions& options);

}  // namespace hilgate::identify
