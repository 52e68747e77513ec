#pragma once
// A record's measured samples of one sensor, resampled onto an even grid, and its truth rebuilt from the
// configuration the record keeps (a profile or a truth CSV is deterministic). A closed-loop record's truth is
// what its stimulus devices measured they applied: their recorded readbacks, interpolated, in place of the
// commanded quantities, as the live run put them into the truth.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bridge/config/model_config.hpp"
#include "bridge/identify/identify.hpp"
#include "models/truth/bench_truth.hpp"

namespace hilgate::identify {

struct RecordColumns {
    std::vector<double> t, y;
};

// One bench quantity's readbacks (SI, the truth quantity's unit) in time order.
struct BenchSeries {
    models::BenchQuantity quantity;
    std::vector<double> t, value;
};

struct RecordSeries {
    config::ModelConfig config;
    std::unique_ptr<models::TruthSource> truth;
    std::map<std::string, RecordColumns> outputs;
    std::vector<BenchSeries> bench;  // a closed-loop record's readbacks (empty: the truth is as commanded)
};

RecordSeries read_record(const std::string& path, const std::string& sensor, const std::string& output);
std::vector<double> rec_truth(RecordSeries& record, const ChannelSpec& spec, const std::vector<double>& t);

}  // namespace hilgate::identify
