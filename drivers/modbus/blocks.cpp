#include "drivers/modbus/blocks.hpp"

#include <algorithm>
#include <numeric>
#include <tuple>

namespace hilgate::modbus {

std::uint8_t read_function(Table table) {
    switch (table) {
        case Table::coil:
            return 1;
        case Table::discrete:
            return 2;
        case Table::input:
            return 4;
        default:
            return 3;
    }
}

tl::expected<std::vector<Block>, std::string> plan_blocks(std::span<const MapEntry> map,
                                                          std::uint32_t default_period_ms,
                                                          BlockLimits limits) {
    auto period = [&](const MapEntry& e) { return e.period_ms ? e.period_ms : default_period_ms; };
    auto width = [](const MapEntry& e) { return std::max<std::uint32_t>(register_count(e), 1); };
    std::vector<std::uint32_t> order(map.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return std::tuple(period(map[a]), map[a].table, map[a].address) <
               std::tuple(period(map[b]), map[b].table, map[b].address);
    });
    std::vector<Block> blocks;
    for (const std::uint32_t i : order) {
        const MapEntry& e = map[i];
        const std::uint32_t limit = is_bit_table(e.table) ? limits.max_bits : limits.max_registers;
        if (width(e) > limit) return tl::unexpected("'" + e.name + "' is wider than one request");
        Block* last = blocks.empty() ? nullptr : &blocks.back();
        const std::uint32_t end = e.address + width(e);
        if (last && last->period_ms == period(e) && last->table == e.table &&
            e.address <= std::uint32_t{last->address} + last->count + limits.max_gap &&
            std::max<std::uint32_t>(end, last->address + last->count) - last->address <= limit) {
            last->count = static_cast<std::uint16_t>(
                std::max<std::uint32_t>(end, last->address + last->count) - last->address);
            last->entries.push_back(i);
            continue;
        }
        blocks.push_back(Block{e.table, e.address, static_cast<std::uint16_t>(width(e)), period(e), {i}});
    }
    return blocks;
}

}  // namespace hilgate::modbus
