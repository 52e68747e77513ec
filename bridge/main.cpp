// hilgate: the thin shell over the command table in bridge/cli.
#include <cstring>
#include <exception>
#include <iostream>
#include <string_view>
#include <vector>

#include "bridge/cli/command.hpp"
#include "bridge/config/config_error.hpp"

namespace {

void print_overview() {
    std::cout << "hilgate " << HILGATE_VERSION_STRING
              << " - hardware-in-the-loop sensor gateway\n\nusage: hilgate <command> [args...]\n\ncommands:\n";
    for (const auto& command : hilgate::cli::commands()) {
        std::cout << "  " << command.name;
        for (std::size_t pad = command.name.size(); pad < 12; ++pad) std::cout << ' ';
        std::cout << command.summary << '\n';
    }
    std::cout << "  help        this list; `hilgate help <command>` shows a command's manual\n"
                 "\ntopics: `hilgate help config [TABLE]` (every configuration table and key),\n"
                 "        `hilgate help stimulus` ([[stimulus]] devices and their profiles)\n";
}

}  // namespace

int main(int argc, char** argv) {
    using namespace hilgate::cli;
    if (argc < 2) {
        print_overview();
        return 2;
    }
    const std::string_view name = argv[1];
    if (name == "help" || name == "--help" || name == "-h") {
        if (argc < 3) {
            print_overview();
            return 0;
        }
        const Command* command = find_command(argv[2]);
        if (!command) {
            const std::vector<std::string_view> args(argv + 3, argv + argc);
            try {
                if (const auto topic = help_topic(argv[2], args)) {
                    std::cout << *topic;
                    return 0;
                }
            } catch (const UsageError& e) {
                std::cerr << "hilgate help: " << e.what() << '\n';
                return 2;
            }
            std::cerr << "hilgate: no command or topic '" << argv[2] << "' (see `hilgate help`)\n";
            return 2;
        }
        std::cout << command->manual();
        return 0;
    }
    if (name == "--version") {
        std::cout << "hilgate " << HILGATE_VERSION_STRING << '\n';
        return 0;
    }
    const Command* command = find_command(name);
    if (!command) {
        std::cerr << "hilgate: no command '" << name << "' (see `hilgate help`)\n";
        return 2;
    }
    try {
        return command->run(argc - 1, argv + 1);
    } catch (const hilgate::config::ConfigError& e) {
        std::cerr << e.what() << '\n';  // file:line: message
        return 2;
    } catch (const UsageError& e) {
        std::cerr << "hilgate " << name << ": " << e.what() << '\n';
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "hilgate " << name << ": " << e.what() << '\n';
        return 2;
    }
}
