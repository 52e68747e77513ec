#pragma once
// Shared by `hilgate emulate modbus` and `hilgate modbus`: link settings from TOML or the command line, value
// schedules (constant / ramp / sine), and stop signals.
#include <atomic>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "drivers/libmodbus/link.hpp"
#include "drivers/modbus/register_map.hpp"

namespace hilgate::cli::modbus_tool {

// "host:port" -> TcpEndpoint; throws UsageError.
modbus::TcpEndpoint parse_endpoint(std::string_view text, int default_port = 502);
// A serial line from a TOML table's keys rtu, baud, parity, data_bits, stop_bits, rs485; throws UsageError
// "file:line: message".
modbus::SerialLine serial_from(const toml::table& t, std::string_view source);
// parity given as N|E|O or none|even|odd.
char parse_parity(std::string_view text);

// A value over time: constant, ramp (sawtooth from -> to over period_s) or sine (offset, amplitude, period_s,
// phase_deg) - the same vocabulary as the ARINC-429 emulator's schedules.
struct Schedule {
    enum class Kind { constant, ramp, sine } kind = Kind::constant;
    double value = 0, from = 0, to = 0, offset = 0, amplitude = 0, period_s = 1, phase_deg = 0;
    double at(double t_s) const;
};
Schedule schedule_from(const toml::node& node, std::string_view source);

[[noreturn]] void fail_at(std::string_view source, const toml::node& node, const std::string& message);
toml::table load_toml(const std::string& path);

void install_stop_signals();
bool stop_requested();
bool take_toggle_request();  // SIGUSR1 since the last call

}  // namespace hilgate::cli::modbus_tool
