#include "drivers/modbus/register_command.hpp"

#include <cmath>
#include <vector>

#include "drivers/number_text.hpp"

namespace hilgate::modbus {

namespace {

using text::number;
using text::trim;

std::vector<std::string_view> split(std::string_view s, char by) {
    std::vector<std::string_view> out;
    for (std::size_t at = 0;;) {
        const auto next = s.find(by, at);
        out.push_back(trim(s.substr(at, next == std::string_view::npos ? std::string_view::npos : next - at)));
        if (next == std::string_view::npos) return out;
        at = next + 1;
    }
}

}  // namespace

tl::expected<RegisterCommand, std::string> parse_register_command(std::string_view text) {
    const auto fail = [&](const std::string& why) {
        return tl::unexpected("'" + std::string(text) + "': " + why +
                              " (a register is TABLE:ADDRESS[:TYPE[:ORDER]][*SCALE][ = VALUE])");
    };
    RegisterCommand c;
    std::string_view lhs = text;
    if (const auto eq = text.find('='); eq != std::string_view::npos) {
        lhs = text.substr(0, eq);
        c.value = number(text.substr(eq + 1));
        if (!c.value) return fail("the value after '=' is not a number");
    }
    lhs = trim(lhs);
    if (const auto star = lhs.find('*'); star != std::string_view::npos) {
        const auto scale = number(lhs.substr(star + 1));
        if (!scale || *scale == 0) return fail("the scale after '*' is not a non-zero number");
        c.entry.scale = *scale;
        lhs = trim(lhs.substr(0, star));
    }
    const auto fields = split(lhs, ':');
    if (fields.size() < 2 || fields.size() > 4) return fail("expected TABLE:ADDRESS");
    const auto table = parse_table(fields[0]);
    if (!table) return fail("table is coil, discrete, input or holding");
    c.entry.table = *table;
    const auto address = number(fields[1]);
    if (!address || *address < 0 || *address > 65535 || *address != std::floor(*address))
        return fail("address is 0..65535");
    c.entry.address = static_cast<std::uint16_t>(*address);
    c.entry.type = is_bit_table(c.entry.table) ? ValueType::boolean : ValueType::u16;
    if (fields.size() > 2) {
        const auto type = parse_value_type(fields[2]);
        if (!type || *type == ValueType::bits || *type == ValueType::string)
            return fail("type is one of bool, u16, i16, u32, i32, f32, u64, i64, f64");
        if (is_bit_table(c.entry.table) != (*type == ValueType::boolean))
            return fail("coils and discrete inputs are bool, registers are not");
        c.entry.type = *type;
    }
    if (fields.size() > 3) {
        const auto order = parse_word_order(fields[3]);
        if (!order) return fail("order is ABCD, CDAB, BADC or DCBA");
        c.entry.order = *order;
    }
    if (c.value && (c.entry.table == Table::input || c.entry.table == Table::discrete))
        return fail(std::string(to_string(c.entry.table)) + " registers are read-only");
    if (c.value) {
        std::uint16_t scratch[4]{};
        if (auto ok = encode(c.entry, *c.value, scratch); !ok)
            return fail("the value does not fit the register: " + std::string(to_string(ok.error())));
    }
    c.entry.name = std::string(text);
    return c;
}

}  // namespace hilgate::modbus
