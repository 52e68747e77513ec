#include <doctest/doctest.h>

#include "drivers/arinc429/word.hpp"

using namespace hilgate::a429;

TEST_CASE("wire order: label MSB in integer bit 0 (ARINC 429 Part 1 tables)") {
    // 0x...C1: low byte 1100 0001 read from bit 0 up gives 1000 0011 = octal 203.
    CHECK(label_of(0x657E40C1u) == 0203);
    CHECK(reverse_bits(0x83) == 0xC1);
    CHECK(reverse_bits(0x01) == 0x80);
    for (int b = 0; b < 256; ++b) CHECK(reverse_bits(reverse_bits(static_cast<std::uint8_t>(b))) == b);
}

TEST_CASE("readable order differs only in the label byte") {
    const Word readable = 0x657E4083u;
    const Word wire = convert_order(readable, LabelOrder::readable, LabelOrder::wire);
    CHECK(wire == 0x657E40C1u);
    CHECK(convert_order(wire, LabelOrder::wire, LabelOrder::readable) == readable);
    CHECK(convert_order(wire, LabelOrder::wire, LabelOrder::wire) == wire);
}

TEST_CASE("fields: SDI bits 9-10, SSM bits 30-31, odd parity in bit 32") {
    // bit 9 -> integer bit 8 (SDI LSB), bit 31 -> integer bit 30 (SSM MSB)
    CHECK(sdi_of(1u << 8) == 1);
    CHECK(sdi_of(1u << 9) == 2);
    CHECK(ssm_of(1u << 29) == 1);
    CHECK(ssm_of(1u << 30) == 2);
    CHECK_FALSE(parity_ok(0x657E40C1u));  // 14 ones: even, so parity is wrong
    CHECK(parity_ok(0xE57E40C1u));        // setting bit 32 makes it odd
    CHECK(with_parity(0x657E40C1u) == 0xE57E40C1u);
    CHECK(with_parity(0x00000001u) == 0x00000001u);
    CHECK(with_parity(0x00000000u) == 0x80000000u);
}

TEST_CASE("make_word places every field") {
    const Word w = make_word(0203, 2, 0x5A5A5, 3);
    CHECK(label_of(w) == 0203);
    CHECK(sdi_of(w) == 2);
    CHECK(((w >> 10) & 0x7FFFF) == 0x5A5A5);
    CHECK(ssm_of(w) == 3);
    CHECK(parity_ok(w));
}

TEST_CASE("label text is octal") {
    CHECK(parse_label("203") == 0203);
    CHECK(parse_label("76") == 076);
    CHECK(parse_label("377") == 0377);
    CHECK_FALSE(parse_label("400"));
    CHECK_FALSE(parse_label("208"));
    CHECK_FALSE(parse_label("19"));
    CHECK_FALSE(parse_label(""));
    CHECK_FALSE(parse_label("2033"));
    CHECK(format_label(076) == "076");
    CHECK(format_label(0203) == "203");
}

TEST_CASE("word text is hex, at most 32 bits") {
    CHECK(parse_word("0x657E40C1") == 0x657E40C1u);
    CHECK(parse_word("657e40c1") == 0x657E40C1u);
    CHECK(parse_word("0X1") == 1u);
    CHECK_FALSE(parse_word("0x1657E40C1"));
    CHECK_FALSE(parse_word("xyz"));
    CHECK_FALSE(parse_word("0x"));
    CHECK_FALSE(parse_word("12 34"));
    CHECK_FALSE(parse_word("-1"));
    CHECK(format_word(0x657E40C1u) == "0x657E40C1");
}
