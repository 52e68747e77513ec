#pragma once
// One campaign cell judged in-process: the bench's models stepped on the model tick, the emulated sensors
// put through their buses' encoding and schedule (EmulatedStreams), and the recorded-sample path of replay
// (Replayer: the Channel / References validation of `hilgate run`), as fast as the CPU goes. Deterministic.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bridge/campaign/campaign_config.hpp"
#include "bridge/engine/summary.hpp"

namespace hilgate::campaign {

struct CellResult {
    std::string error;                // a rig problem: the cell could not be run (JUnit <error>)
    double inject_s = 0;              // the scheduled start
    std::optional<double> applied_s;  // first time a delivered sample differed from the healthy one
    std::optional<double> detected_s;
    std::string parameter, reasons;  // which parameter failed, and why
    std::vector<engine::FalseAlarm> false_alarms;
    double end_s = 0;
    double wall_s = 0;
    std::uint64_t samples = 0, model_steps = 0;
    bool interrupted = false;  // Ctrl-C stopped a live (SUT) cell while it ran: not judged, not journaled

    std::optional<double> ttd_s() const {
        return detected_s ? std::optional<double>(*detected_s - inject_s) : std::nullopt;
    }
    bool detected_within(double max_ttd_s) const { return ttd_s() && *ttd_s() <= max_ttd_s + 1e-9; }
};

// `duration_s`: how far the cell runs (a search probe needs no more than its window to detect).
CellResult judge_cell(const CampaignConfig& c, const RowSpec& row, double magnitude, std::uint64_t seed,
                      double duration_s);
// The same for a configuration already built (tests: a bench file with its own [[fault]]).
CellResult judge_config(const config::BridgeConfig& config, std::string_view target, double duration_s);

}  // namespace hilgate::campaign
