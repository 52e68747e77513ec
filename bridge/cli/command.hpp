#pragma once
// The CLI is a table of commands; each command parses its own arguments and returns its exit code.
// Exit codes: 0 success, 1 the job ran but its verdict failed (e.g. demo summary), 2 bad input or configuration.
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace CLI {
class App;
}

namespace hilgate::cli {

struct Command {
    std::string_view name;     // first word after `hilgate`
    std::string_view summary;  // one line for `hilgate help`
    std::string (*manual)();   // `hilgate help <name>`: synopsis, description, options, examples, exit codes
    int (*run)(int argc, char** argv);  // argv[0] is the command name
};

std::span<const Command> commands();
// `hilgate help <topic>` for references that are no command's manual ("stimulus").
std::optional<std::string> help_topic(std::string_view name, std::span<const std::string_view> args = {});
const Command* find_command(std::string_view name);

// Bad input on the command line or in a file: main prints one line "hilgate: <what>" and exits 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Parses argv with CLI11; --help prints the manual and exits 0, a parse error throws UsageError.
// Returns false when the caller should return 0 straight away (help was printed).
bool parse(CLI::App& app, int argc, char** argv, const std::string& manual);

}  // namespace hilgate::cli
