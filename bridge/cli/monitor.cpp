// `hilgate monitor <bus>`: a live table of what a bus carries, with rates, decoded values and error counters.
// One row per bus; each bus implements its entry in bridge/cli/monitor_<bus>.cpp.
#include <vector>

#include "bridge/cli/command.hpp"
#include "bridge/cli/subcommand.hpp"

namespace hilgate::cli {

int run_monitor_a429(int argc, char** argv);
int run_monitor_can(int argc, char** argv);

namespace {
// One row per bus: {"a429", "...", run_monitor_a429}, with the function declared above the table.
const std::vector<Subcommand> kMonitor{
    {"a429", "serial ARINC-429 converter: per label/SDI rates, intervals, values, errors", run_monitor_a429},
    {"can", "SocketCAN bus: per-id rates, DLC, CANaerospace/DBC values, message-code errors", run_monitor_can},
};
}  // namespace

int run_monitor(int argc, char** argv) { return dispatch("monitor", kMonitor, argc, argv); }
std::string monitor_manual() {
    return manual_with_table(
    "hilgate monitor <bus> [options]\n\n"
    "Shows a live terminal table of a bus: per label / identifier the count, rate, interval against its\n"
    "limits, the last value in engineering units and every error counter. --json streams the same data.\n",
        kMonitor);
}

}  // namespace hilgate::cli
