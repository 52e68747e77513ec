#pragma once
// The server's four tables as plain arrays, sized from a register map. Pure: the request handler reads and
// writes it, the server shell guards it with a mutex and the bridge updates it through the map.
#include <cstdint>
#include <span>
#include <vector>

#include "drivers/modbus/register_map.hpp"

namespace hilgate::modbus {

struct TableImage {
    std::uint16_t start = 0;            // first protocol address held
    std::vector<std::uint16_t> values;  // registers, or one 0/1 per bit for coil/discrete tables

    // True when [address, address + count) lies inside the table (count >= 1).
    bool holds(std::uint32_t address, std::uint32_t count) const {
        return count > 0 && address >= start && address + count <= start + values.size();
    }
    std::span<std::uint16_t> at(std::uint16_t address, std::uint16_t count) {
        return std::span(values).subspan(address - start, count);
    }
    std::span<const std::uint16_t> at(std::uint16_t address, std::uint16_t count) const {
        return std::span(values).subspan(address - start, count);
    }
};

struct RegisterImage {
    TableImage coils, discretes, inputs, holdings;

    TableImage& table(Table t);
    const TableImage& table(Table t) const;
};

// Each table spans from its lowest to its highest mapped address (`spare` extra registers after the end, so
// clients probing just past the map still get values rather than exceptions when a device is known to do so).
RegisterImage image_for(std::span<const MapEntry> map, std::uint16_t spare = 0);

}  // namespace hilgate::modbus
