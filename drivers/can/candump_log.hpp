#pragma once
// The can-utils log format (`candump -l` / `-L`, `canplayer -I`): one frame per line,
//   (1436509052.249713) vcan0 044#2A366C2BBA     classic, 3 hex digits = 11-bit id, 8 = 29-bit id
//   (1436509052.249713) vcan0 123#R              remote frame (optionally #R<len>)
//   (1436509052.249713) vcan0 123##1112233       CAN FD: flags nibble (BRS=1, ESI=2), then data
// An 8-digit id with bit 29 (CAN_ERR_FLAG) set is an error frame. Lines that do not start with '(' are
// comments and are skipped, as canplayer does. Parsing and formatting never allocate.
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>
#include <tl/expected.hpp>

#include "drivers/can/frame.hpp"

namespace hilgate::can {

struct LogRecord {
    CanFrame frame;              // frame.timestamp_ns holds the log's timestamp
    std::string_view interface;  // points into the parsed line
};

enum class LogError : std::uint8_t { bad_timestamp, bad_interface, bad_id, bad_data, bad_length, bad_flags };
std::string_view to_string(LogError e);

// A record, nullopt for a comment or blank line, or what is wrong with it.
tl::expected<std::optional<LogRecord>, LogError> parse_log_line(std::string_view line);

// Longest line: "(" 20 "." 6 ") " 15-char interface " " 8-digit id "##" flag 128 hex digits.
inline constexpr std::size_t kMaxLogLine = 192;
using LogLineBuffer = std::array<char, kMaxLogLine>;
// The line as candump -l writes it (no newline), built in `buffer`.
std::string_view format_log_line(const CanFrame& frame, std::string_view interface, LogLineBuffer& buffer);
// Just the frame part ("044#2A366C2BBA"), as cansend takes it.
std::string_view format_frame(const CanFrame& frame, LogLineBuffer& buffer);

}  // namespace hilgate::can
