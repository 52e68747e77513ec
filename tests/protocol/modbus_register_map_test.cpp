#include <doctest/doctest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drivers/modbus/map_toml.hpp"
#include "drivers/modbus/register_map.hpp"

using namespace hilgate::modbus;

namespace {
MapEntry entry(ValueType type, WordOrder order = WordOrder::abcd, double scale = 1.0, double offset = 0.0) {
    MapEntry e;
    e.name = "x";
    e.type = type;
    e.order = order;
    e.scale = scale;
    e.offset = offset;
    return e;
}
}  // namespace

TEST_CASE("123456.0f = 0x47F12000 lands on the wire in each of the four word orders") {
    REQUIRE(std::bit_cast<std::uint32_t>(123456.0f) == 0x47F12000u);
    struct Row {
        WordOrder order;
        std::uint16_t r0, r1;
    };
    for (const Row row : {Row{WordOrder::abcd, 0x47F1, 0x2000}, Row{WordOrder::cdab, 0x2000, 0x47F1},
                          Row{WordOrder::badc, 0xF147, 0x0020}, Row{WordOrder::dcba, 0x0020, 0xF147}}) {
        CAPTURE(to_string(row.order));
        std::array<std::uint16_t, 2> regs{};
        REQUIRE(encode(entry(ValueType::f32, row.order), 123456.0, regs));
        CHECK(regs[0] == row.r0);
        CHECK(regs[1] == row.r1);
        const std::array<std::uint16_t, 2> wire{row.r0, row.r1};
        CHECK(decode(entry(ValueType::f32, row.order), wire).value() == 123456.0);
    }
}

TEST_CASE("64-bit values: CDAB puts the least significant register first, BADC swaps bytes in place") {
    // 1.0 as IEEE-754 double is 0x3FF0000000000000.
    std::array<std::uint16_t, 4> regs{};
    REQUIRE(encode(entry(ValueType::f64, WordOrder::abcd), 1.0, regs));
    CHECK(regs == std::array<std::uint16_t, 4>{0x3FF0, 0, 0, 0});
    REQUIRE(encode(entry(ValueType::f64, WordOrder::cdab), 1.0, regs));
    CHECK(regs == std::array<std::uint16_t, 4>{0, 0, 0, 0x3FF0});
    REQUIRE(encode(entry(ValueType::f64, WordOrder::badc), 1.0, regs));
    CHECK(regs == std::array<std::uint16_t, 4>{0xF03F, 0, 0, 0});
    REQUIRE(encode(entry(ValueType::u64, WordOrder::dcba), static_cast<double>(0x0102030405060000ULL),
                   regs));  // exact in a double
    CHECK(regs == std::array<std::uint16_t, 4>{0x0000, 0x0605, 0x0403, 0x0201});
    const std::array<std::uint16_t, 4> wire{0xFFFF, 0xFFFF, 0xFFFF, 0xFFFE};
    CHECK(decode(entry(ValueType::i64), wire).value() == -2.0);
}

TEST_CASE("integers are two's complement, scaled, and never wrap") {
    std::array<std::uint16_t, 2> regs{};
    REQUIRE(encode(entry(ValueType::i16), -2.0, regs));
    CHECK(regs[0] == 0xFFFE);
    CHECK(encode(entry(ValueType::i16), 32768.0, regs).error() == CodecError::out_of_range);
    CHECK(encode(entry(ValueType::u16), -1.0, regs).error() == CodecError::out_of_range);
    CHECK(encode(entry(ValueType::u16), 65535.0, regs));
    CHECK(encode(entry(ValueType::u32), 4294967296.0, regs).error() == CodecError::out_of_range);
    CHECK(encode(entry(ValueType::i32), std::nan(""), regs).error() == CodecError::not_a_number);
    // 0.1 ft resolution with a -1000 ft offset: 35000 ft -> raw 360000 = 0x00057E40.
    const MapEntry alt = entry(ValueType::u32, WordOrder::abcd, 0.1, -1000.0);
    REQUIRE(encode(alt, 35000.0, regs));
    CHECK(regs == std::array<std::uint16_t, 2>{0x0005, 0x7E40});
    CHECK(decode(alt, regs).value() == doctest::Approx(35000.0));
    const std::array<std::uint16_t, 2> minus_one{0xFFFF, 0xFFFF};
    CHECK(decode(entry(ValueType::i32), minus_one).value() == -1.0);
    CHECK(decode(entry(ValueType::u32, WordOrder::cdab), std::array<std::uint16_t, 2>{0x0001, 0x0002})
              .value() == 0x00020001);
    CHECK(decode(entry(ValueType::u32), std::array<std::uint16_t, 1>{1}).error() == CodecError::short_input);
    // -0.0f (0x80000000) keeps its sign through a zero offset (found by the fuzzer).
    CHECK(std::signbit(decode(entry(ValueType::f32), std::array<std::uint16_t, 2>{0x8000, 0x0000}).value()));
}

TEST_CASE("bit fields change only their own bits; booleans are 0/1") {
    MapEntry field = entry(ValueType::bits);
    field.bit_offset = 4;
    field.bit_width = 3;
    std::array<std::uint16_t, 1> reg{0xFFFF};
    REQUIRE(encode(field, 5.0, reg));
    CHECK(reg[0] == 0xFFDF);  // bits 4..6 = 101
    CHECK(decode(field, reg).value() == 5.0);
    CHECK(encode(field, 8.0, reg).error() == CodecError::out_of_range);
    REQUIRE(encode(entry(ValueType::boolean), 3.0, reg));
    CHECK(reg[0] == 1);
}

TEST_CASE("strings pack two characters per register, high byte first") {
    MapEntry s = entry(ValueType::string);
    s.string_registers = 3;
    std::array<std::uint16_t, 3> regs{};
    REQUIRE(encode_string(s, "ADC", regs));
    CHECK(regs == std::array<std::uint16_t, 3>{0x4144, 0x4300, 0x0000});
    CHECK(decode_string(s, regs).value() == "ADC");
    CHECK(encode_string(s, "1234567", regs).error() == CodecError::out_of_range);
    CHECK(encode(s, 1.0, regs).error() == CodecError::not_numeric);
}

TEST_CASE("TOML register maps parse with defaults and report file:line errors") {
    const auto map = parse_register_map(R"(
[[register]]
name = "altitude_ft"
table = "holding"
address = 10
type = "f32"
order = "cdab"
unit = "ft"

[[register]]
name = "valid"
table = "coil"
address = 0
)",
                                        "adc.toml");
    REQUIRE(map);
    REQUIRE(map->size() == 2);
    CHECK((*map)[0].order == WordOrder::cdab);
    CHECK((*map)[0].address == 10);
    CHECK((*map)[1].type == ValueType::boolean);
    const auto bad =
        parse_register_map("[[register]]\nname = \"a\"\ntable = \"holding\"\naddress = 70000\n", "m.toml");
    REQUIRE(!bad);
    CHECK(bad.error().what() == "m.toml:4: address must be 0..65535");
    const auto coil_float = parse_register_map(
        "[[register]]\nname = \"a\"\ntable = \"coil\"\naddress = 1\ntype = \"f32\"\n", "m.toml");
    REQUIRE(!coil_float);
    CHECK(coil_float.error().line == 1);
    const auto dup = parse_register_map(
        "[[register]]\nname='a'\ntable='holding'\naddress=1\n[[register]]\nname='a'\ntable='holding'"
        "\naddress=2\n",
        "m.toml");
    REQUIRE(!dup);
    CHECK(dup.error().line == 5);
}
