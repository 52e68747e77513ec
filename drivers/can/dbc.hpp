#pragma once
// Imports the part of a DBC file that real device files use: BO_ (messages), SG_ (signals, including simple
// multiplexing M / m<n>) and VAL_ (value names). Every other section (VERSION, NS_, BS_, BU_, CM_, BA_DEF_,
// BA_, VAL_TABLE_, ...) is skipped, including multi-line quoted comments. Errors carry the line number.
#include <cstddef>
#include <string>
#include <string_view>
#include <tl/expected.hpp>

#include "drivers/can/signal_map.hpp"

namespace hilgate::can {

struct DbcError {
    std::size_t line = 0;  // 1-based
    std::string message;
};

tl::expected<SignalMap, DbcError> parse_dbc(std::string_view text);
// Reads and parses a file; line 0 in the error: the file cannot be read.
tl::expected<SignalMap, DbcError> read_dbc(const std::string& path);
// The same with the error as "path:line: message".
tl::expected<SignalMap, std::string> load_dbc(const std::string& path);

}  // namespace hilgate::can
