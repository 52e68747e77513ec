#include "bridge/cli/subcommand.hpp"

#include <string>

#include "bridge/cli/command.hpp"

namespace hilgate::cli {

int dispatch(std::string_view parent, std::span<const Subcommand> table, int argc, char** argv) {
    std::string buses;
    for (const auto& sub : table) buses += (buses.empty() ? "" : "|") + std::string(sub.bus);
    if (argc < 2) throw UsageError("which bus? usage: hilgate " + std::string(parent) + " " + buses + " ...");
    for (const auto& sub : table)
        if (sub.bus == argv[1]) return sub.run(argc - 1, argv + 1);
    throw UsageError("unknown bus '" + std::string(argv[1]) + "' (one of: " + buses + ")");
}

std::string manual_with_table(std::string_view intro, std::span<const Subcommand> table) {
    std::string out(intro);
    out += "\nBUSES\n";
    for (const auto& sub : table) {
        out += "  " + std::string(sub.bus);
        out.append(sub.bus.size() < 10 ? 10 - sub.bus.size() : 1, ' ');
        out += std::string(sub.summary) + "\n";
    }
    out += "\n`hilgate <command> <bus> --help` shows the options for one bus.\n";
    return out;
}

}  // namespace hilgate::cli
