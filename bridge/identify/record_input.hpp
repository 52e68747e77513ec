#pragma once
// A record's measured samples of one sensor, resampled onto an even grid, and its truth rebuilt from the
// configuration the record keeps (a profile or a truth CSV is deterministic; a stimulus readback is not
// kept).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bridge/config/model_config.hpp"
#include "bridge/identify/identify.hpp"

namespace hilgate::identify {

struct RecordColumns {
    std::vector<double> t, y;
};

struct RecordSeries {
    config::ModelConfig config;
    std::unique_ptr<models::TruthSource> truth;
    std::map<std::string, RecordColumns> outputs;
};

RecordSeries read_record(const std::string& path, const std::string& sensor, const std::string& output);
std::vector<double> rec_truth(RecordSeries& record, const ChannelSpec& spec, const std::vector<double>& t);

}  // namespace hilgate::identify
