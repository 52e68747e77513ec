#include "drivers/modbus/register_image.hpp"

#include <algorithm>

namespace hilgate::modbus {

TableImage& RegisterImage::table(Table t) {
    switch (t) {
        case Table::coil:
            return coils;
        case Table::discrete:
            return discretes;
        case Table::input:
            return inputs;
        default:
            return holdings;
    }
}
const TableImage& RegisterImage::table(Table t) const {
    return const_cast<RegisterImage*>(this)->table(t);
}

RegisterImage image_for(std::span<const MapEntry> map, std::uint16_t spare) {
    RegisterImage image;
    for (auto t : {Table::coil, Table::discrete, Table::input, Table::holding}) {
        std::uint32_t lo = 0x10000, hi = 0;
        for (const auto& e : map) {
            if (e.table != t) continue;
            lo = std::min<std::uint32_t>(lo, e.address);
            hi = std::max<std::uint32_t>(hi, e.address + std::max<std::uint32_t>(register_count(e), 1));
        }
        if (hi == 0) continue;
        hi = std::min<std::uint32_t>(hi + spare, 0x10000);
        auto& table = image.table(t);
        table.start = static_cast<std::uint16_t>(lo);
        table.values.assign(hi - lo, 0);
    }
    return image;
}

}  // namespace hilgate::modbus
