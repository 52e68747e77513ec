#pragma once
// A stimulus device's command set as data (bridge/stimulus/profiles/*.toml, or a file of the user's): how to
// bring it up, switch its mode, command and read back each quantity it applies, ask its status and errors,
// and put it in its safe state. Shipped profiles are compiled in and selected by name, like the label database.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/units.hpp"

namespace hilgate::stimulus {

enum class Terminator : std::uint8_t { lf, cr, crlf };
// How the profile's commands travel: SCPI-style text lines (TCP or serial), or register expressions over
// Modbus TCP / RTU (bridge/stimulus/modbus_link.hpp).
enum class Transport : std::uint8_t { scpi, modbus };
std::string_view to_string(Terminator t);
std::string_view terminator_text(Terminator t);  // "\n", "\r", "\r\n"

// One quantity the device applies (a test set's altitude, a rate table's position).
struct ProfileQuantity {
    std::string name;          // "altitude"
    std::string truth;         // the truth quantity it realises by default ("pressure_altitude_m")
    std::string unit;          // the device's unit ("ft"); set-points and readbacks are in it
    std::string rate_unit;     // of its slew rate ("ft/min"); empty: the device takes no rate
    units::Conversion to_si;   // device unit -> SI
    units::Conversion rate_to_si;
    std::string set;           // "SOUR:PRES ALT,{value}"
    std::string set_query;     // reads the set-point back (empty: cannot)
    std::string rate;          // "SOUR:RATE ALT,{rate}" (empty: no rate command)
    std::string rate_query;
    std::string measure;       // the actual value ("MEAS:PRES? ALT")
    bool measure_flag = false;  // the measure reply is "value,flag": flag 1 = in limits (at set-point)
    double min = -1e300, max = 1e300;  // device units
    double max_rate = 0;        // rate units (0: no limit); also limits how fast hilgate moves the set-point
    std::uint32_t settled_mask = 0;  // status-query bits that mean "at set-point" (0: not from status)
    double tolerance = 0;       // device units: hilgate's own at-set-point rule
    double resolution = 0.01;   // device units: set-points are sent rounded to it, read back within half of it
};

struct Profile {
    std::string name;
    std::string description;
    Transport transport = Transport::scpi;
    Terminator terminator = Terminator::lf;
    int default_port = 5025;  // 502 for Modbus
    int timeout_ms = 500;
    bool echo_header = false;  // replies may start with the command's header (":SENS:PRES 1.23")
    std::string identify;      // "*IDN?" (empty: none)
    std::vector<std::string> init;
    std::string control, measure, hold;  // mode commands (measure / hold may be empty)
    std::string error_query;             // "SYST:ERR?": a reply whose leading integer is 0 means no error
    std::string status_query;            // an integer of status bits (settled_mask)
    std::vector<std::string> safe;       // the safe-state sequence (go to ground, mode off)
    std::string safe_query, safe_reply;  // optional confirmation that the safe state is reached
    std::vector<ProfileQuantity> quantities;
    std::string file;  // where it came from ("<built-in druck-adts405>" or a path)

    const ProfileQuantity* find(std::string_view quantity) const;
};

// Every key a profile may have (`hilgate help stimulus` documents each; a test keeps the two together).
inline constexpr std::string_view kProfileKeys[] = {
    "name",    "description", "transport", "terminator",   "default_port", "timeout_ms", "echo_header",
    "identify", "init",       "control",      "measure",      "hold",       "error_query",
    "status_query", "safe",   "safe_query",   "safe_reply",   "quantity"};
inline constexpr std::string_view kProfileQuantityKeys[] = {
    "name",    "truth",   "unit",         "rate_unit", "set",       "set_query", "rate",      "rate_query",
    "measure", "measure_flag", "min",     "max",       "max_rate",  "settled_mask", "tolerance", "resolution"};

// Parses a profile; errors are config::ConfigError at the file's line.
Profile parse_profile(std::string_view text, const std::string& file);
// A shipped profile by name, or a file path (anything with a '/' or ending in .toml).
Profile load_profile(const std::string& name_or_path, const std::string& from_file = {}, int from_line = 0);
std::vector<std::string_view> shipped_profiles();

// "{value}" / "{rate}" in a command template filled with a number in plain decimal.
std::string fill(std::string_view command_template, double value);
// The number a reply carries, after an echoed header when the profile says so: "MEAS:PRES ALT,1234.5" ->
// 1234.5, "1234.5" -> 1234.5; fields after a comma are returned in `flag` (the in-limits flag). Empty when the
// reply is not a number (garbage).
struct Reply {
    double value = 0;
    std::optional<double> flag;
};
// `query`: what was asked; an echo of it (without '?', any case) is taken off first ("R:P 1,12.5" to ":R:P 1").
std::optional<Reply> parse_reply(std::string_view reply, bool echo_header, std::string_view query = {});
// A SCPI error-queue reply: 0 = no error; the code otherwise (empty: not an error reply at all).
std::optional<int> parse_error_code(std::string_view reply);

}  // namespace hilgate::stimulus
