#pragma once
// Commands named by a bus as their second word (`hilgate emulate a429`, `hilgate monitor can`) dispatch through
// a table of these; each bus implements its entry in its own file.
#include <span>
#include <string>
#include <string_view>

namespace hilgate::cli {

struct Subcommand {
    std::string_view bus;      // second word
    std::string_view summary;  // one line in the parent's manual
    int (*run)(int argc, char** argv);  // argv[0] is the bus word
};

// Runs argv[1] from `table`; argv[0] is the parent command's name. Throws UsageError for a missing/unknown bus.
int dispatch(std::string_view parent, std::span<const Subcommand> table, int argc, char** argv);
// The parent's manual: `intro` followed by one line per bus.
std::string manual_with_table(std::string_view intro, std::span<const Subcommand> table);

}  // namespace hilgate::cli
