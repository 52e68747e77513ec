// Fuzzes the register-map decoder: arbitrary type, word order, scale, bit field and register contents must
// decode without crashing, and whatever a numeric type decodes to must encode back to the same registers.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "drivers/modbus/register_map.hpp"

using namespace hilgate::modbus;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 4) return 0;
    MapEntry e;
    e.type = static_cast<ValueType>(data[0] % 11);
    e.order = static_cast<WordOrder>(data[1] % 4);
    e.bit_offset = data[2] % 17;
    e.bit_width = data[3] % 18;
    e.string_registers = data[2] % 8;
    std::array<std::uint16_t, 8> regs{};
    const std::size_t n = std::min<std::size_t>((size - 4) / 2, regs.size());
    std::memcpy(regs.data(), data + 4, n * 2);
    const auto src = std::span<const std::uint16_t>(regs.data(), n);
    if (e.type == ValueType::string) {
        (void)decode_string(e, src);
        return 0;
    }
    const auto value = decode(e, src);
    if (!value || e.type == ValueType::bits || e.type == ValueType::boolean || std::isnan(*value)) return 0;
    if (e.type == ValueType::u64 || e.type == ValueType::i64) return 0;  // wider than a double's mantissa
    std::array<std::uint16_t, 8> back{};
    if (!encode(e, *value, back)) __builtin_trap();
    for (std::size_t i = 0; i < register_count(e); ++i)
        if (back[i] != regs[i]) __builtin_trap();
    return 0;
}
