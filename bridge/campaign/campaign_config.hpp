#pragma once
// A fault campaign file: the bench (an `include` of a run configuration), a matrix of fault type x target x
// magnitudes x start times, the seeds, the acceptance per cell and minimum-detectable searches. Parsed into
// plain structs and validated once (every fault the matrix makes is parsed as a [[fault]] would be); errors
// are ConfigError at file:line.
//
//   include = ["demo.toml"]
//   [campaign]   name, seeds = [1, 2, 3] (or repeats = N: seeds 1..N), duration_s (default: the bench's)
//   [acceptance] max_ttd_s (default 10), false_alarms (default 0), p_detect (default 1.0): every row's
//   [[matrix]]   target (or targets = [...]), type, magnitudes = [...] (key: the type's own, or
//   magnitude_key),
//                start_s = [...] (or one number), for_s (window length, default 60), fault = { other keys },
//                acceptance = { ... } (overrides)
//   [[search]]   target, type, from, to, resolution, within_s, start_s, for_s, p_detect, fault = { ... }
//   [sut]        parameter, condition, window_s: the system under test judges (sut_judge.hpp), not hilgate
#include <toml++/toml.h>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bridge/campaign/sut_condition.hpp"
#include "bridge/config/bridge_config.hpp"

namespace hilgate::campaign {

struct Acceptance {
    double max_ttd_s = 10;  // detected later than this after the injection: a late detection
    int false_alarms = 0;   // FAILED transitions no fault explains, allowed per cell
    double p_detect = 1.0;  // the row's required fraction of seeds detected in time
};

// One row of the matrix: a fault at one magnitude and start time, run once per seed.
struct RowSpec {
    std::string target;         // "<sensor>.<output>"
    std::string type;           // a [[fault]] type
    std::string magnitude_key;  // the [[fault]] key the magnitude goes to ("" for a type without one)
    double magnitude = 0;
    double start_s = 0;
    double for_s = 60;
    toml::table extra;  // further [[fault]] keys
    Acceptance acceptance;
    std::string file;
    int line = 0;
};

struct SearchSpec {
    RowSpec row;  // magnitude unset: bisected in [from, to]
    double from = 0, to = 0, resolution = 0;
};

// [sut]: the cells run live in real time, and a cell's detection is the system under test reacting: the first
// time `condition` turns true on its output after the injection, within `window_s`. Turning true before the
// injection is a false alarm. Its output is a bench parameter read from a bus the SUT writes, or an MQTT topic
// on the bench's broker (a number, or JSON with a number "value").
struct SutSpec {
    std::size_t parameter = 0;  // into bench.parameters (without a topic)
    std::string topic;          // set: the SUT's output is this MQTT topic (a filter)
    SutCondition condition;
    std::optional<double> window_s;  // unset: each row's for_s
    std::string file;
    int line = 0;
};

struct CampaignConfig {
    std::string path;
    std::string name;
    config::BridgeConfig bench;  // the included run configuration (its own [[fault]]s are not injected)
    std::vector<std::uint64_t> seeds;
    double duration_s = 0;
    std::vector<RowSpec> rows;
    std::vector<SearchSpec> searches;
    std::optional<SutSpec> sut;  // set: the system under test is the judge
};

// True when the file's top level has a [campaign] table (hilgate check tells the two kinds apart).
bool is_campaign_document(const toml::table& document);
bool is_campaign_file(const std::string& path);  // a file that does not parse is not (its own error follows)
CampaignConfig load_campaign(const std::string& path);

// The [[fault]] key a type's magnitude is ("" when it has none: stuck, dropout).
std::string_view default_magnitude_key(std::string_view type);
// The bench configuration of one run: the row's fault alone, at this magnitude, with this run seed.
config::BridgeConfig cell_config(const CampaignConfig& c, const RowSpec& row, double magnitude,
                                 std::uint64_t seed);
// "rate_per_s=3" / "ssm=0" / "" : the magnitude as the JUnit name and the tables show it.
std::string magnitude_label(const RowSpec& row, double magnitude);
// How names show numbers: whole numbers keep one decimal ("3.0", "160.0"), others the shortest form.
std::string number_text(double v);

}  // namespace hilgate::campaign
