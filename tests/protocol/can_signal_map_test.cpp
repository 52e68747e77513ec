// Signal placement against bit layouts worked out by hand, and the DBC importer against a small test file.
#include <doctest/doctest.h>

#include <fstream>

#include "drivers/can/dbc.hpp"

using namespace hilgate::can;

namespace {
Signal sig(std::uint16_t start, std::uint16_t len, ByteOrder order, bool is_signed = false) {
    Signal s;
    s.start_bit = start;
    s.length = len;
    s.order = order;
    s.is_signed = is_signed;
    return s;
}
const std::array<std::uint8_t, 8> kData{0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC, 0xDE, 0xF0};
}  // namespace

TEST_CASE("Intel signals read little-endian from the start bit up") {
    CHECK(extract_raw(kData, sig(0, 16, ByteOrder::intel)) == 0x3412);
    CHECK(extract_raw(kData, sig(4, 8, ByteOrder::intel)) ==
          0x41);  // high nibble of 0x12, low nibble of 0x34
    CHECK(extract_raw(kData, sig(0, 64, ByteOrder::intel)) == 0xF0DEBC9A78563412ull);
    CHECK(!extract_raw(std::span(kData).first(2), sig(8, 16, ByteOrder::intel)));  // needs 3 bytes
}

TEST_CASE("Motorola signals start at their MSB and run into the next byte") {
    // start bit 7 (MSB of byte 0), 16 bits: bytes 0,1 big-endian = 0x1234.
    CHECK(extract_raw(kData, sig(7, 16, ByteOrder::motorola)) == 0x1234);
    // start bit 3 (bit 3 of byte 0), 8 bits: low nibble of 0x12 (2) then high nibble of 0x34 (3) -> 0x23.
    CHECK(extract_raw(kData, sig(3, 8, ByteOrder::motorola)) == 0x23);
    CHECK(bytes_needed(sig(3, 8, ByteOrder::motorola)) == 2);
}

TEST_CASE("signed values, scale and offset, and insert as the inverse of extract") {
    Signal t = sig(0, 12, ByteOrder::intel, true);
    t.scale = 0.1;
    t.offset = -40;
    std::array<std::uint8_t, 8> d{};
    CHECK(insert_raw(d, t, 0xFFF));  // -1 in 12 bits
    CHECK(d[0] == 0xFF);
    CHECK(d[1] == 0x0F);
    CHECK(to_integer(t, 0xFFF) == -1);
    CHECK(to_physical(t, 0xFFF) == doctest::Approx(-40.1));
    CanFrame f;
    REQUIRE(encode_signal(t, 25.0, f));  // (25 + 40) / 0.1 = 650 = 0x28A
    CHECK(f.len == 2);
    CHECK(f.data[0] == 0x8A);
    CHECK(f.data[1] == 0x02);
    CHECK(encode_signal(t, 1e6, f).error() == EncodeSignalError::out_of_range);
    Signal m = sig(7, 16, ByteOrder::motorola);
    std::array<std::uint8_t, 8> e{};
    insert_raw(e, m, 0xBEEF);
    CHECK(e[0] == 0xBE);
    CHECK(e[1] == 0xEF);
}

namespace {
constexpr const char* kTestDbc = R"(VERSION ""

NS_ :
    CM_
    BA_DEF_

BS_:

BU_: ADC NAV

BO_ 801 AirData: 8 ADC
 SG_ Altitude : 7|16@0+ (1,-1000) [-1000|50000] "ft" NAV
 SG_ Speed : 16|12@1+ (0.5,0) [0|2047.5] "kn" NAV
 SG_ Temp : 28|8@1- (1,0) [-128|127] "degC" NAV
 SG_ Status : 36|2@1+ (1,0) [0|3] "" NAV

BO_ 2147484416 NavMux: 8 NAV
 SG_ Page M : 0|8@1+ (1,0) [0|255] "" ADC
 SG_ Latitude m1 : 8|32@1- (1E-007,0) [-90|90] "deg" ADC
 SG_ Heading m2 : 8|16@1+ (0.01,0) [0|360] "deg" ADC

CM_ SG_ 801 Altitude "Pressure altitude;
spans two lines with SG_ inside";
BA_DEF_ SG_  "GenSigStartValue" INT 0 10000;
VAL_ 801 Status 0 "fail" 1 "no_data" 2 "test" 3 "normal" ;
)";
}

TEST_CASE("the DBC importer reads messages, signals, multiplexing and value names") {
    const auto map = parse_dbc(kTestDbc);
    REQUIRE_MESSAGE(map, (map ? std::string() : map.error().message));  // error() of a success is UB
    REQUIRE(map->messages.size() == 2);
    const MessageDef* air = map->find(801, false);
    REQUIRE(air);
    CHECK(air->name == "AirData");
    CHECK(air->transmitter == "ADC");
    REQUIRE(air->signals.size() == 4);
    CHECK(air->signals[0].order == ByteOrder::motorola);
    CHECK(air->signals[0].offset == -1000);
    CHECK(air->signals[0].unit == "ft");
    CHECK(air->signals[2].is_signed);
    REQUIRE(air->signals[3].value_names.size() == 4);
    CHECK(air->signals[3].name_of(3)->name == "normal");
    const MessageDef* nav = map->find(768, true);  // 2147484416 = 0x80000300: 29-bit id 0x300
    REQUIRE(nav);
    CHECK(nav->multiplexor == 0);
    CHECK(nav->signals[1].mux == MuxRole::multiplexed);
    CHECK(nav->signals[2].mux_value == 2);

    // Altitude 11000 ft -> raw 12000 = 0x2EE0 big-endian in bytes 0-1; speed 250 kn -> raw 500 = 0x1F4 in
    // bits 16-27; temp -56 -> 0xC8 in bits 28-35; status 3 in bits 36-37.
    CanFrame f;
    f.id = 801;
    f.len = 8;
    const std::array<std::uint8_t, 8> bytes{0x2E, 0xE0, 0xF4, 0x81, 0x3C, 0x00, 0x00, 0x00};
    std::copy(bytes.begin(), bytes.end(), f.data.begin());
    std::array<SignalValue, 4> v;
    decode_message(*air, f, v);
    CHECK(v[0].value == 11000);
    CHECK(v[1].value == 250);
    CHECK(v[2].value == -56);
    CHECK(v[3].raw == 3);

    CanFrame page2;
    page2.extended = true;
    page2.id = 0x300;
    page2.len = 8;
    page2.data[0] = 2;
    page2.data[1] = 0x50;  // 0x4650 = 18000 -> 180.00 deg
    page2.data[2] = 0x46;
    std::array<SignalValue, 3> n;
    decode_message(*nav, page2, n);
    CHECK(n[0].raw == 2);
    CHECK(!n[1].present);  // latitude is on page 1
    CHECK(n[2].present);
    CHECK(n[2].value == doctest::Approx(180.0));
}

TEST_CASE("DBC errors name the line") {
    auto bad = parse_dbc("BO_ 100 M: 8 X\n SG_ S : 60|8@1+ (1,0) [0|0] \"\" X\n");
    REQUIRE(!bad);
    CHECK(bad.error().line == 2);  // 60 + 8 bits do not fit in 8 bytes
    auto orphan = parse_dbc("VERSION \"\"\n\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\n");
    CHECK(orphan.error().line == 3);
    auto syntax = parse_dbc("BO_ 100 M: 8 X\n SG_ S : 0|8@2+ (1,0) [0|0] \"\" X\n");
    CHECK(syntax.error().line == 2);
    auto val = parse_dbc("BO_ 100 M: 8 X\nVAL_ 100 Nope 1 \"x\" ;\n");
    CHECK(val.error().line == 2);
    const auto missing = load_dbc("/nonexistent/file.dbc");
    CHECK(missing.error() == "/nonexistent/file.dbc:0: cannot open DBC file");
}
