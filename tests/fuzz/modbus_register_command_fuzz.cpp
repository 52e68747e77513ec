// Fuzzes the register-expression parser of Modbus stimulus profiles: any text parses or is refused without a
// crash, and what parses is consistent (a write's value fits its register, reads and writes keep their table).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "drivers/modbus/register_command.hpp"

using namespace hilgate::modbus;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const auto c = parse_register_command(text);
    if (!c) return 0;
    if (c->value) {
        if (c->entry.table == Table::input || c->entry.table == Table::discrete) std::abort();
        std::uint16_t regs[4]{};
        if (!encode(c->entry, *c->value, regs)) std::abort();
    }
    if (is_bit_table(c->entry.table) != (c->entry.type == ValueType::boolean)) std::abort();
    return 0;
}
