#pragma once
// Poll planning: map entries of one table and period that sit next to each other are read with one request.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <tl/expected.hpp>

#include "drivers/modbus/register_map.hpp"

namespace hilgate::modbus {

struct Block {
    Table table = Table::holding;
    std::uint16_t address = 0;
    std::uint16_t count = 0;  // registers or bits in the request
    std::uint32_t period_ms = 0;
    std::vector<std::uint32_t> entries;  // indices into the map, in address order
};

struct BlockLimits {
    std::uint16_t max_registers = 125;  // FC 3/4 limit
    std::uint16_t max_bits = 2000;      // FC 1/2 limit
    std::uint16_t max_gap = 0;          // unmapped registers a block may read across to save a request
};

// Function code that reads a table (1, 2, 4, 3).
std::uint8_t read_function(Table table);

// Blocks sorted by (period, table, address). Entries with period 0 get `default_period_ms`. Overlapping
// entries share a block; an entry wider than one request is an error.
tl::expected<std::vector<Block>, std::string> plan_blocks(std::span<const MapEntry> map,
                                                          std::uint32_t default_period_ms,
                                                          BlockLimits limits = {});

}  // namespace hilgate::modbus
