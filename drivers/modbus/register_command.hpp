#pragma once
// A register expression: the words a Modbus stimulus profile speaks where a SCPI profile has command text.
//   holding:100:f32 = 1234.5        writes (holding registers or coils)
//   input:200:f32:CDAB*0.1          reads (any table)
// Grammar: TABLE:ADDRESS[:TYPE[:ORDER]][*SCALE][ = VALUE]. TYPE defaults to bool for coil/discrete and u16
// for registers; ORDER to ABCD; SCALE (engineering = raw x SCALE) to 1. Pure: no I/O.
#include <optional>
#include <string>
#include <string_view>

#include <tl/expected.hpp>

#include "drivers/modbus/register_map.hpp"

namespace hilgate::modbus {

struct RegisterCommand {
    MapEntry entry;
    std::optional<double> value;  // a write's value (engineering units); empty: a read
};

// Errors say what is wrong with the text, for a profile's file:line message.
tl::expected<RegisterCommand, std::string> parse_register_command(std::string_view text);

}  // namespace hilgate::modbus
