// Register expressions, the commands of a Modbus stimulus profile.
#include <doctest/doctest.h>

#include "drivers/modbus/register_command.hpp"

using namespace hilgate::modbus;

TEST_CASE("a register expression names the table, address, type, order and scale, and a write's value") {
    const auto w = parse_register_command("holding:100:f32 = 1234.5");
    REQUIRE(w);
    CHECK(w->entry.table == Table::holding);
    CHECK(w->entry.address == 100);
    CHECK(w->entry.type == ValueType::f32);
    CHECK(w->entry.order == WordOrder::abcd);
    CHECK(w->value == 1234.5);

    const auto r = parse_register_command(" input:65535:i32:cdab*0.1 ");
    REQUIRE(r);
    CHECK(r->entry.table == Table::input);
    CHECK(r->entry.address == 65535);
    CHECK(r->entry.type == ValueType::i32);
    CHECK(r->entry.order == WordOrder::cdab);
    CHECK(r->entry.scale == 0.1);
    CHECK(!r->value);

    // Defaults: a register is one u16, a coil a bool.
    CHECK(parse_register_command("input:10")->entry.type == ValueType::u16);
    CHECK(parse_register_command("coil:0 = 1")->entry.type == ValueType::boolean);
    CHECK(parse_register_command("discrete:3")->entry.type == ValueType::boolean);
    CHECK(parse_register_command("holding:4:i16*0.1 = -12.5")->value == -12.5);
}

TEST_CASE("a malformed register expression is refused with what is wrong") {
    const auto why = [](const char* text) {
        const auto c = parse_register_command(text);
        REQUIRE(!c);
        return c.error();
    };
    CHECK(why("holding").find("TABLE:ADDRESS") != std::string::npos);
    CHECK(why("register:1").find("table is") != std::string::npos);
    CHECK(why("holding:65536").find("address") != std::string::npos);
    CHECK(why("holding:1.5").find("address") != std::string::npos);
    CHECK(why("holding:1:float").find("type") != std::string::npos);
    CHECK(why("holding:1:f32:ACBD").find("order") != std::string::npos);
    CHECK(why("holding:1:f32 = abc").find("not a number") != std::string::npos);
    CHECK(why("holding:1*0 = 1").find("scale") != std::string::npos);
    CHECK(why("coil:1:u16").find("bool") != std::string::npos);
    CHECK(why("input:1 = 5").find("read-only") != std::string::npos);
    CHECK(why("discrete:1 = 1").find("read-only") != std::string::npos);
    CHECK(why("holding:1:u16 = 70000").find("does not fit") != std::string::npos);
    CHECK(why("holding:1:i16*0.1 = 4000").find("does not fit") != std::string::npos);
    CHECK(why("holding:1:string").find("type") != std::string::npos);
}
