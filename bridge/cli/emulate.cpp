// `hilgate emulate <bus>`: emulated sensors transmitting on real or virtual buses, like a bus analyser's
// transmit list. One row per bus; each bus implements its entry in bridge/cli/emulate_<bus>.cpp.
#include <vector>

#include "bridge/cli/command.hpp"
#include "bridge/cli/subcommand.hpp"

namespace hilgate::cli {

int run_emulate_a429(int argc, char** argv);
int run_emulate_modbus(int argc, char** argv);
int run_emulate_testset(int argc, char** argv);

namespace {
// One row per bus: {"a429", "...", run_emulate_a429}, with the function declared above the table.
const std::vector<Subcommand> kEmulate{
    {"a429", "serial ARINC-429 converter transmitting a schedule of labels", run_emulate_a429},
    {"modbus", "Modbus TCP server / RTU slave serving a schedule (default: an air-data test set)", run_emulate_modbus},
    {"testset", "stimulus instrument (SCPI test set, rate table) obeying a shipped profile", run_emulate_testset},
};
}  // namespace

int run_emulate(int argc, char** argv) { return dispatch("emulate", kEmulate, argc, argv); }
std::string emulate_manual() {
    return manual_with_table(
    "hilgate emulate <bus> [options]\n\n"
    "Runs an emulated device on a real port or a virtual bus: values come from a schedule or from the\n"
    "sensor models, so a bench can run without the hardware.\n",
        kEmulate);
}

}  // namespace hilgate::cli
