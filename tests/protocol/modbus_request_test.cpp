#include <doctest/doctest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "drivers/modbus/blocks.hpp"
#include "drivers/modbus/framing.hpp"
#include "drivers/modbus/request.hpp"

using namespace hilgate::modbus;

namespace {
MapEntry reg(std::string name, Table table, std::uint16_t address, ValueType type,
             std::uint32_t period_ms = 0) {
    MapEntry e;
    e.name = std::move(name);
    e.table = table;
    e.address = address;
    e.type = type;
    e.period_ms = period_ms;
    return e;
}
RegisterImage small_image() {
    std::vector<MapEntry> map(3);
    map[0] = reg("alt", Table::holding, 100, ValueType::f32);
    map[1] = reg("ias", Table::holding, 102, ValueType::f32);
    map[2] = reg("ok", Table::coil, 0, ValueType::boolean);
    RegisterImage image = image_for(map);
    image.holdings.values = {0x47F1, 0x2000, 0x1234, 0x5678};
    return image;
}
std::vector<std::uint8_t> bytes(const PduBuffer& out, const Reply& r) {
    return {out.begin(), out.begin() + static_cast<std::ptrdiff_t>(r.length)};
}
}  // namespace

TEST_CASE("FC3 reads registers big-endian with a byte count") {
    RegisterImage image = small_image();
    PduBuffer out{};
    const std::array<std::uint8_t, 5> req{0x03, 0x00, 0x64, 0x00, 0x02};
    const Reply r = handle_request(req, image, out);
    CHECK(bytes(out, r) == std::vector<std::uint8_t>{0x03, 0x04, 0x47, 0xF1, 0x20, 0x00});
}

TEST_CASE("addresses outside the map, bad counts and unknown functions get the spec's exception codes") {
    RegisterImage image = small_image();
    PduBuffer out{};
    const auto run = [&](std::vector<std::uint8_t> req) {
        return bytes(out, handle_request(req, image, out));
    };
    CHECK(run({0x03, 0x00, 0x63, 0x00, 0x01}) == std::vector<std::uint8_t>{0x83, 0x02});  // below the map
    CHECK(run({0x03, 0x00, 0x67, 0x00, 0x02}) == std::vector<std::uint8_t>{0x83, 0x02});  // runs past the end
    CHECK(run({0x03, 0x00, 0x64, 0x00, 0x00}) == std::vector<std::uint8_t>{0x83, 0x03});  // zero count
    CHECK(run({0x03, 0x00, 0x64, 0x00, 0x7E}) == std::vector<std::uint8_t>{0x83, 0x03});  // 126 > 125
    CHECK(run({0x04, 0x00, 0x00, 0x00, 0x01}) == std::vector<std::uint8_t>{0x84, 0x02});  // no input table
    CHECK(run({0x2B, 0x0E, 0x01, 0x00}) == std::vector<std::uint8_t>{0xAB, 0x01});        // unsupported FC
    CHECK(run({0x03, 0x00}) == std::vector<std::uint8_t>{0x83, 0x03});                    // truncated
    CHECK(run({0x05, 0x00, 0x00, 0x12, 0x34}) == std::vector<std::uint8_t>{0x85, 0x03});  // coil not 0/FF00
    CHECK(run({}).empty());
}

TEST_CASE("writes echo the request and report the range they changed") {
    RegisterImage image = small_image();
    PduBuffer out{};
    const std::array<std::uint8_t, 5> coil_on{0x05, 0x00, 0x00, 0xFF, 0x00};
    Reply r = handle_request(coil_on, image, out);
    CHECK(bytes(out, r) == std::vector<std::uint8_t>(coil_on.begin(), coil_on.end()));
    CHECK(image.coils.values[0] == 1);
    const std::array<std::uint8_t, 10> fc16{0x10, 0x00, 0x65, 0x00, 0x02, 0x04, 0xAA, 0xBB, 0xCC, 0xDD};
    r = handle_request(fc16, image, out);
    CHECK(bytes(out, r) == std::vector<std::uint8_t>{0x10, 0x00, 0x65, 0x00, 0x02});
    CHECK(r.wrote);
    CHECK(r.write_address == 101);
    CHECK(image.holdings.values == std::vector<std::uint16_t>{0x47F1, 0xAABB, 0xCCDD, 0x5678});
    const std::array<std::uint8_t, 9> bad_count{0x10, 0x00, 0x65, 0x00, 0x02, 0x03, 0xAA, 0xBB, 0xCC};
    CHECK(bytes(out, handle_request(bad_count, image, out)) == std::vector<std::uint8_t>{0x90, 0x03});
    const std::array<std::uint8_t, 7> fc15{0x0F, 0x00, 0x00, 0x00, 0x01, 0x01, 0x00};
    CHECK(bytes(out, handle_request(fc15, image, out)) == std::vector<std::uint8_t>{0x0F, 0, 0, 0, 1});
    CHECK(image.coils.values[0] == 0);
}

TEST_CASE("FC1 packs coils LSB first") {
    std::vector<MapEntry> map(10);
    for (std::uint16_t i = 0; i < 10; ++i)
        map[i] = reg(std::to_string(i), Table::coil, i, ValueType::boolean);
    RegisterImage image = image_for(map);
    image.coils.values = {1, 0, 1, 1, 0, 0, 0, 0, 0, 1};
    PduBuffer out{};
    const std::array<std::uint8_t, 5> req{0x01, 0x00, 0x00, 0x00, 0x0A};
    CHECK(bytes(out, handle_request(req, image, out)) == std::vector<std::uint8_t>{0x01, 0x02, 0x0D, 0x02});
}

TEST_CASE("CRC-16/MODBUS of the spec's example request 01 03 00 00 00 0A is 0xCDC5 (C5 CD on the wire)") {
    const std::array<std::uint8_t, 6> req{0x01, 0x03, 0x00, 0x00, 0x00, 0x0A};
    CHECK(crc16(req) == 0xCDC5);
    std::array<std::uint8_t, kMaxRtuAdu> adu{};
    const std::array<std::uint8_t, 5> pdu{0x03, 0x00, 0x00, 0x00, 0x0A};
    const std::size_t n = rtu_response(1, pdu, adu);
    REQUIRE(n == 8);
    CHECK(adu[6] == 0xC5);
    CHECK(adu[7] == 0xCD);
    CHECK(rtu_crc_ok(std::span<const std::uint8_t>(adu.data(), n)));
    rtu_response(1, pdu, adu, true);
    CHECK(!rtu_crc_ok(std::span<const std::uint8_t>(adu.data(), n)));
}

TEST_CASE("the MBAP framer cuts by the length field, across partial reads and back-to-back frames") {
    MbapFramer framer;
    const std::vector<std::uint8_t> two{0x00, 0x01, 0x00, 0x00, 0x00, 0x06, 0x11, 0x03, 0x00, 0x6B, 0x00,
                                        0x03, 0x00, 0x02, 0x00, 0x00, 0x00, 0x03, 0x11, 0x2B, 0x0E};
    std::optional<FrameError> error;
    auto feed = [&](std::size_t from, std::size_t to) {
        std::copy(two.begin() + static_cast<std::ptrdiff_t>(from),
                  two.begin() + static_cast<std::ptrdiff_t>(to), framer.space().begin());
        framer.commit(to - from);
    };
    feed(0, 5);
    CHECK(!framer.next(error));
    CHECK(!error);
    feed(5, two.size());
    auto first = framer.next(error);
    REQUIRE(first);
    CHECK(first->transaction == 1);
    CHECK(first->unit == 0x11);
    CHECK(first->pdu.size() == 5);
    auto second = framer.next(error);
    REQUIRE(second);
    CHECK(second->transaction == 2);
    CHECK(second->pdu.size() == 2);  // an unknown function is still framed; the handler answers it
    CHECK(!framer.next(error));
    const std::vector<std::uint8_t> bad{0x00, 0x01, 0x12, 0x34, 0x00, 0x06, 0x11};
    std::copy(bad.begin(), bad.end(), framer.space().begin());
    framer.commit(bad.size());
    CHECK(!framer.next(error));
    CHECK(error == FrameError::bad_protocol_id);
}

TEST_CASE("block planning merges adjacent registers of one table and period, and no further") {
    std::vector<MapEntry> map(5);
    map[0] = reg("a", Table::holding, 0, ValueType::f32);
    map[1] = reg("b", Table::holding, 2, ValueType::f32);
    map[2] = reg("c", Table::holding, 5, ValueType::u16);
    map[3] = reg("d", Table::input, 4, ValueType::u16);
    map[4] = reg("e", Table::holding, 4, ValueType::u16, 1000);
    const auto blocks = plan_blocks(map, 100);
    REQUIRE(blocks);
    REQUIRE(blocks->size() == 4);
    CHECK((*blocks)[0].table == Table::input);  // sorted by period, then table (input before holding)
    CHECK((*blocks)[1].address == 0);
    CHECK((*blocks)[1].count == 4);  // a and b; c is one register further than adjacent
    CHECK((*blocks)[1].entries == std::vector<std::uint32_t>{0, 1});
    CHECK((*blocks)[2].address == 5);
    CHECK((*blocks)[3].period_ms == 1000);
    const auto gap = plan_blocks(map, 100, BlockLimits{.max_gap = 1});
    REQUIRE(gap);
    CHECK((*gap)[1].count == 6);
    std::vector<MapEntry> wide(2);
    wide[0] = reg("x", Table::holding, 0, ValueType::f64);
    wide[1] = reg("y", Table::holding, 4, ValueType::f64);
    const auto limited = plan_blocks(wide, 100, BlockLimits{.max_registers = 6});
    REQUIRE(limited);
    CHECK(limited->size() == 2);
}
