#pragma once
// The verdict of a run: every injected fault against its detection (time to detect, recovery), and every
// FAILED transition that no fault explains (a false alarm). Pure: built from the configuration's fault
// windows and the health events.
#include <optional>
#include <string>
#include <vector>

#include "bridge/engine/campaign.hpp"
#include "bridge/engine/channel.hpp"

namespace hilgate::engine {

struct FaultOutcome {
    FaultWindow fault;
    std::string parameter;
    std::optional<double> detected_s;  // first FAILED at or after the start
    std::optional<double> recovered_s;  // first OK after the end
    std::string reasons;                // why it was declared failed
    bool open = false;                  // not detected, and the run was stopped inside its window: not judged
};

struct FalseAlarm {
    std::string parameter;
    double t_s;
    std::string reasons;
};

struct Summary {
    std::vector<FaultOutcome> faults;
    std::vector<FalseAlarm> false_alarms;
    std::vector<std::string> faults_without_parameter;  // a window whose target no parameter validates
    std::size_t suspect_events = 0;                     // SUSPECT episodes that did not become FAILED
    std::vector<FaultWindow> not_reached;               // scheduled to start after the run ended
    double end_s = 0;
    // A run stopped by a signal: a fault whose window was still open and not yet detected is not judged.
    void stopped_early();
    bool passed() const;    // nothing missed, no false alarm: over what the run reached
    bool complete() const;  // every scheduled fault started and was judged
    std::string_view verdict() const;  // PASS, FAIL, or INCOMPLETE (passed but not complete: stopped early)
    std::string text() const;
};

// `grace_s`: how long after a fault ends a parameter may still be failed (recovery) without a false alarm.
Summary summarise(const std::vector<FaultWindow>& windows, const std::vector<HealthEvent>& events,
                  const std::vector<std::string>& parameter_models, const std::vector<std::string>& parameter_names,
                  double end_s, double grace_s);

// A run's verdict over its configured parameters, with the bridge's recovery grace: live runs and replays.
constexpr double kRecoveryGraceS = 10.0;
Summary summarise(const std::vector<FaultWindow>& windows, const std::vector<HealthEvent>& events,
                  const std::vector<config::ParameterConfig>& parameters, double end_s);

}  // namespace hilgate::engine
