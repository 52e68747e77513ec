#pragma once
// Register maps in TOML: one [[register]] table per parameter.
//   [[register]]
//   name = "altitude_ft"   table = "holding"   address = 0   type = "f32"   order = "ABCD"
//   scale = 1.0   offset = 0.0   unit = "ft"   period_ms = 10      (bits: bit = 3, width = 2; string: length
//   = 8)
#include <string>
#include <string_view>
#include <vector>

#include <tl/expected.hpp>

#include "drivers/modbus/register_map.hpp"

namespace hilgate::modbus {

struct MapError {
    std::string source;
    int line = 0;
    std::string message;
    std::string what() const { return source + ":" + std::to_string(line) + ": " + message; }
};

// Parses every [[register]] of a TOML document (other keys are left to the caller's own parser). A map
// needs unique names, types that suit their table (coil/discrete hold "bool"), and addresses inside 0..65535.
tl::expected<std::vector<MapEntry>, MapError> parse_register_map(std::string_view toml_text,
                                                                 std::string_view source);

}  // namespace hilgate::modbus
