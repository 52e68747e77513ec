// CANaerospace against frames computed by hand from the spec's layout (header bytes, big-endian data).
#include <doctest/doctest.h>

#include <cmath>

#include "drivers/can/canaerospace.hpp"

using namespace hilgate;

namespace {
can::CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
    can::CanFrame f;
    f.id = id;
    f.len = static_cast<std::uint8_t>(bytes.size());
    std::copy(bytes.begin(), bytes.end(), f.data.begin());
    return f;
}
}  // namespace

TEST_CASE("a FLOAT indicated airspeed frame decodes header and big-endian value") {
    // id 315 (0x13B), node 10, FLOAT, service 0, message code 7; 51.5 m/s = 0x424E0000 as IEEE-754 single.
    const auto m = canas::parse(frame(0x13B, {0x0A, 0x02, 0x00, 0x07, 0x42, 0x4E, 0x00, 0x00}));
    REQUIRE(m);
    CHECK(m->id == 315);
    CHECK(m->node_id == 10);
    CHECK(m->data_type == 2);
    CHECK(m->message_code == 7);
    const auto v = canas::value_of(*m);
    REQUIRE(v);
    CHECK(v->count == 1);
    CHECK(v->element[0] == 51.5);
    const auto* p = canas::find_parameter(m->id);
    REQUIRE(p);
    CHECK(p->name == "indicated_airspeed");
    CHECK(p->unit == "m/s");
}

TEST_CASE("integer types sign-extend from their element width") {
    // SHORT -2 = 0xFFFE; USHORT 65534; CHAR -128 = 0x80; LONG -100000 = 0xFFFE7960.
    CHECK(canas::value_of(*canas::parse(frame(300, {1, 6, 0, 0, 0xFF, 0xFE}))).value().element[0] == -2);
    CHECK(canas::value_of(*canas::parse(frame(300, {1, 7, 0, 0, 0xFF, 0xFE}))).value().element[0] == 65534);
    CHECK(canas::value_of(*canas::parse(frame(300, {1, 9, 0, 0, 0x80}))).value().element[0] == -128);
    CHECK(
        canas::value_of(*canas::parse(frame(300, {1, 3, 0, 0, 0xFF, 0xFE, 0x79, 0x60}))).value().element[0] ==
        -100000);
    // SHORT2: two big-endian int16: 0x0102 = 258 and 0x8000 = -32768.
    const auto two = canas::value_of(*canas::parse(frame(300, {1, 12, 0, 0, 0x01, 0x02, 0x80, 0x00})));
    REQUIRE(two);
    CHECK(two->count == 2);
    CHECK(two->element[0] == 258);
    CHECK(two->element[1] == -32768);
    // UCHAR4 and ACHAR2 ("OK").
    const auto four = canas::value_of(*canas::parse(frame(300, {1, 16, 0, 0, 1, 2, 3, 250}))).value();
    CHECK(four.element[3] == 250);
    const auto text = canas::value_of(*canas::parse(frame(300, {1, 24, 0, 0, 'O', 'K'}))).value();
    CHECK(text.element[0] == 'O');
    CHECK(text.element[1] == 'K');
}

TEST_CASE("short frames, remote frames, extended ids and unknown types are errors") {
    CHECK(canas::parse(frame(300, {1, 2, 0})).error() == canas::DecodeError::too_short);
    CHECK(canas::parse(frame(300, {1, 2, 0, 0, 0x42, 0x4E})).error() == canas::DecodeError::too_short);
    auto rtr = frame(300, {});
    rtr.rtr = true;
    CHECK(canas::parse(rtr).error() == canas::DecodeError::remote_frame);
    auto fd = frame(300, {1, 2, 0, 0, 0x42, 0x4E, 0, 0});
    fd.fd = true;
    CHECK(canas::parse(fd).error() == canas::DecodeError::fd_frame);
    auto ext = frame(300, {1, 2, 0, 0, 0, 0, 0, 0});
    ext.extended = true;
    CHECK(canas::parse(ext).error() == canas::DecodeError::not_standard_id);
    const auto user = canas::parse(frame(1800, {1, 150, 0, 0, 9, 9}));
    REQUIRE(user);  // the header of a user-defined type is valid ...
    CHECK(user->data_len == 2);
    CHECK(canas::value_of(*user).error() == canas::DecodeError::unknown_type);  // ... its value is not ours
}

TEST_CASE("encoding produces the hand-computed frame and rejects values that do not fit") {
    const double ias = 51.5;
    const auto m = canas::make_message(315, 10, canas::DataType::float_, 0, 7, std::span(&ias, 1));
    REQUIRE(m);
    const auto f = canas::to_frame(*m);
    CHECK(f.id == 0x13B);
    CHECK(f.len == 8);
    const std::array<std::uint8_t, 8> expected{0x0A, 0x02, 0x00, 0x07, 0x42, 0x4E, 0x00, 0x00};
    CHECK(std::equal(expected.begin(), expected.end(), f.data.begin()));
    const std::array<double, 2> pair{-1, 40000};
    CHECK(canas::make_message(300, 1, canas::DataType::short2, 0, 0, pair).error() ==
          canas::DecodeError::bad_value);
    const double nan = std::nan("");
    CHECK(!canas::make_message(300, 1, canas::DataType::float_, 0, 0, std::span(&nan, 1)));
    const double minus_two = -2;
    const auto s = canas::to_frame(
        *canas::make_message(300, 1, canas::DataType::short_, 0, 0, std::span(&minus_two, 1)));
    CHECK(s.len == 6);
    CHECK(s.data[4] == 0xFF);
    CHECK(s.data[5] == 0xFE);
}

TEST_CASE("the message code checker counts lost and repeated frames per id, across the 255 -> 0 wrap") {
    canas::MessageCodeChecker c;
    using V = canas::MessageCodeChecker::Verdict;
    CHECK(c.check(315, 254) == V::first);
    CHECK(c.check(315, 255) == V::in_sequence);
    CHECK(c.check(315, 0) == V::in_sequence);  // wraps
    CHECK(c.check(315, 3) == V::lost);         // 1 and 2 missing
    CHECK(c.check(315, 3) == V::repeated);
    CHECK(c.check(321, 9) == V::first);  // another id has its own counter
    CHECK(c.lost(315) == 2);
    CHECK(c.repeated(315) == 1);
    CHECK(c.lost(321) == 0);
    CHECK(c.total_lost() == 2);
}

TEST_CASE("the standard id table covers flight state and navigation with their units") {
    CHECK(canas::find_parameter(300)->to_si == doctest::Approx(9.80665));  // g on the bus
    CHECK(canas::find_parameter(322)->name == "standard_altitude");
    CHECK(canas::find_parameter(326)->to_si == 100);  // hPa -> Pa
    CHECK(canas::find_parameter(1070)->name == "radio_height");
    CHECK(canas::find_parameter(1036)->unit == "deg");
    CHECK(canas::find_parameter(340) == nullptr);
    // The track-error ids, checked against libcanaerospace param_id/nod_default.h (CANaerospace 1.7 table).
    CHECK(canas::find_parameter(1043)->name == "gps_track_error_angle");
    CHECK(canas::find_parameter(1043)->unit == "deg");
    CHECK(canas::find_parameter(1044)->name == "gps_glideslope_deviation");
    CHECK(canas::find_parameter(1044)->unit == "m");
    CHECK(canas::find_parameter(1056)->name == "ins_track_error_angle");
    CHECK(canas::find_parameter(1056)->unit == "deg");
    CHECK(canas::find_parameter(1066)->name == "aux_nav_track_error_angle");
    CHECK(canas::find_parameter(1066)->unit == "deg");
    std::size_t flight = 0, nav = 0;
    for (const auto& p : canas::standard_parameters()) {
        flight += p.id >= 300 && p.id <= 339;
        nav += p.id >= 1036 && p.id <= 1074;
    }
    CHECK(flight == 40);
    CHECK(nav == 39);
    CHECK(canas::range_of(315) == canas::IdRange::normal_operation);
    CHECK(canas::range_of(100) == canas::IdRange::emergency_event);
    CHECK(canas::range_of(2031) == canas::IdRange::node_service_low);
}
