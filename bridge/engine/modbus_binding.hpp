#pragma once
// The register a Modbus binding names (address, table, type, order, scale, offset, unit), shared by the
// republishing server and the polling client so both read the same keys the same way.
#include <initializer_list>
#include <string>

#include "bridge/config/bridge_config.hpp"
#include "drivers/modbus/register_map.hpp"
#include "drivers/units.hpp"

namespace hilgate::engine {

struct RegisterBinding {
    modbus::MapEntry entry;
    units::Conversion unit;  // the register's engineering unit <-> SI
};

// Reads the register keys of `b` (the caller has checked which keys are allowed). Errors are ConfigError at
// the binding; `tables` are the tables this direction can use.
RegisterBinding register_binding(const config::Binding& b, std::string name, std::initializer_list<modbus::Table> tables);

}  // namespace hilgate::engine
