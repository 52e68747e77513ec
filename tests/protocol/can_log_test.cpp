// candump log lines against the can-utils format (lib.c sprint_canframe / parse_canframe).
#include <doctest/doctest.h>

#include <string>

#include "drivers/can/candump_log.hpp"

using namespace hilgate::can;

TEST_CASE("the can-utils example line parses to the frame it names") {
    const auto r = parse_log_line("(1436509052.249713) vcan0 044#2A366C2BBA\n");
    REQUIRE(r);
    REQUIRE(r->has_value());
    const auto& rec = **r;
    CHECK(rec.interface == "vcan0");
    CHECK(rec.frame.id == 0x044);
    CHECK(!rec.frame.extended);
    CHECK(rec.frame.len == 5);
    CHECK(rec.frame.data[0] == 0x2A);
    CHECK(rec.frame.data[4] == 0xBA);
    CHECK(rec.frame.timestamp_ns == 1436509052249713000);
}

TEST_CASE("extended, remote, FD and error frames") {
    auto ext = parse_log_line("(1.000001) can1 1234ABCD#00FF").value().value();
    CHECK(ext.frame.extended);
    CHECK(ext.frame.id == 0x1234ABCD);
    auto rtr = parse_log_line("(1.5) vcan0 123#R").value().value();
    CHECK(rtr.frame.rtr);
    CHECK(rtr.frame.len == 0);
    CHECK(rtr.frame.timestamp_ns == 1'500'000'000);
    CHECK(parse_log_line("(1.5) vcan0 123#R3").value().value().frame.len == 3);
    auto fd = parse_log_line(
                  "(2.000000) vcan0 321##1"
                  "00112233445566778899AABB")
                  .value()
                  .value();
    CHECK(fd.frame.fd);
    CHECK(fd.frame.fd_flags == kFdBitRateSwitch);
    CHECK(fd.frame.len == 12);
    CHECK(fd.frame.data[11] == 0xBB);
    auto err = parse_log_line("(3.000000) vcan0 20000040#0000000000000000").value().value();
    CHECK(err.frame.error);
    CHECK(err.frame.id == 0x40);  // bus-off class
}

TEST_CASE("comments are skipped and malformed lines are errors") {
    CHECK(!parse_log_line("# recorded on the bench").value().has_value());
    CHECK(!parse_log_line("").value().has_value());
    CHECK(parse_log_line("(abc) vcan0 123#00").error() == LogError::bad_timestamp);
    CHECK(parse_log_line("(1.0) vcan0 12#00").error() == LogError::bad_id);
    CHECK(parse_log_line("(1.0) vcan0 800#00").error() == LogError::bad_id);
    CHECK(parse_log_line("(1.0) vcan0 123#0").error() == LogError::bad_data);
    CHECK(parse_log_line("(1.0) vcan0 123#001122334455667788").error() == LogError::bad_data);
    CHECK(parse_log_line("(1.0) vcan0 123##1"
                         "001122334455667788")
              .error() == LogError::bad_length);  // 9 bytes
    CHECK(parse_log_line("(1.0) vcan0").error() == LogError::bad_interface);
}

TEST_CASE("formatting writes what candump -l writes, and parsing it back gives the same frame") {
    LogLineBuffer buf;
    CanFrame f;
    f.id = 0x044;
    f.len = 5;
    const std::array<std::uint8_t, 5> bytes{0x2A, 0x36, 0x6C, 0x2B, 0xBA};
    std::copy(bytes.begin(), bytes.end(), f.data.begin());
    f.timestamp_ns = 1436509052249713000;
    CHECK(format_log_line(f, "vcan0", buf) == "(1436509052.249713) vcan0 044#2A366C2BBA");
    f.timestamp_ns = 1'000'002'000;  // seconds pad to 10 digits
    CHECK(format_log_line(f, "can0", buf) == "(0000000001.000002) can0 044#2A366C2BBA");
    CanFrame r;
    r.id = 0x1ABCDEF0;
    r.extended = true;
    r.rtr = true;
    r.len = 2;
    CHECK(format_frame(r, buf) == "1ABCDEF0#R2");
    CanFrame fd;
    fd.id = 0x7FF;
    fd.fd = true;
    fd.fd_flags = kFdBitRateSwitch | kFdErrorStateIndicator;
    fd.len = 2;
    fd.data[0] = 0xDE;
    fd.data[1] = 0xAD;
    CHECK(format_frame(fd, buf) == "7FF##3DEAD");
    const auto line = std::string(format_log_line(fd, "vcan3", buf));
    const auto back = parse_log_line(line).value().value();
    CHECK(same_on_wire(back.frame, fd));
    CHECK(back.interface == "vcan3");
}
