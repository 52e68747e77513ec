#pragma once
// A campaign run: the matrix expanded into cells (row x seed) judged over N worker threads, each row's
// detection probability, false-alarm rate and time-to-detect distribution against its acceptance, and the
// minimum-detectable searches bisected on the same cells. Stoppable between cells; finished cells are passed
// to a journal as they complete so a later run can resume from them.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bridge/campaign/campaign_config.hpp"
#include "bridge/campaign/cell_judge.hpp"

namespace hilgate::campaign {

enum class Verdict { pass, failure, error, skipped };
std::string_view to_string(Verdict v);

struct CellRecord {
    std::string id;         // unique: "<classname>/<name>", also the journal's key
    std::string suite;      // the parameter the target feeds (a JUnit testsuite)
    std::string classname;  // "baro_altitude.drift"
    std::string name;       // "rate=3.0 start=160 seed=2"
    std::size_t row = 0;    // into CampaignResult::rows (matrix cells only)
    double magnitude = 0;
    std::uint64_t seed = 0;
    CellResult result;
    Verdict verdict = Verdict::pass;
    std::string message;  // why it failed, errored or was skipped
};

struct RowResult {
    const RowSpec* spec = nullptr;
    std::string suite, classname, label;  // label: "rate=3.0 start=160"
    std::size_t cells = 0, run = 0, detected = 0, with_false_alarms = 0, errors = 0;
    double p_detect = 0, p_false_alarm = 0;
    std::vector<double> ttd_s;  // sorted, detected cells only
    std::optional<double> median_ttd_s() const;
    std::optional<double> max_ttd_s() const;
    bool passed = false;
    std::string message;
};

struct SearchProbe {
    double magnitude = 0;
    double p_detect = 0;
};

struct SearchResult {
    const SearchSpec* spec = nullptr;
    std::string suite, classname;
    std::optional<double> min_detectable;  // the smallest magnitude found detected at the required level
    double lower = 0, upper = 0;           // the interval it lies in: undetected at lower, detected at upper
    std::vector<SearchProbe> probes;
    std::string message;  // "not detected even at to", "detected already at from", ...
};

struct CampaignResult {
    std::vector<CellRecord> cells;
    std::vector<RowResult> rows;
    std::vector<SearchResult> searches;
    bool interrupted = false;
    double wall_s = 0;
    int exit_code() const;  // 0 every row and cell passed, 1 otherwise
};

struct RunControl {
    unsigned jobs = 1;
    const std::atomic<bool>* stop = nullptr;         // set: no new cell starts
    std::map<std::string, CellResult> resumed;       // cells already judged (by id)
    std::function<void(const CellRecord&)> on_cell;  // a newly judged cell (under a lock)
    std::function<void(std::size_t done, std::size_t total)> on_progress;
};

CampaignResult run_campaign(const CampaignConfig& c, const RunControl& control);

// The parameter validated from a target model output (its name), or the target itself.
std::string suite_of(const config::BridgeConfig& bench, const std::string& target);

}  // namespace hilgate::campaign
