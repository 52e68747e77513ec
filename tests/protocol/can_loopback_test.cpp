// The in-process bus: delivery between endpoints, filters, overflow counting, error frames, the eventfd.
#include <doctest/doctest.h>
#include <poll.h>

#include "drivers/can/loopback.hpp"

using namespace hilgate::can;

namespace {
bool readable(int fd) {
    pollfd p{fd, POLLIN, 0};
    return ::poll(&p, 1, 0) == 1;
}
CanFrame data_frame(std::uint32_t id, std::uint8_t first) {
    CanFrame f;
    f.id = id;
    f.len = 1;
    f.data[0] = first;
    return f;
}
}  // namespace

TEST_CASE("a frame sent on one endpoint reaches the others, not the sender, and wakes their fd") {
    auto a = LoopbackBus::open("test-bus-1").value();
    auto b = LoopbackBus::open("test-bus-1").value();
    auto other = LoopbackBus::open("test-bus-2").value();
    CHECK(!readable(b->fd()));
    REQUIRE(a->send(data_frame(0x123, 7)));
    CHECK(readable(b->fd()));
    CanFrame got;
    REQUIRE(b->receive(got).value());
    CHECK(got.id == 0x123);
    CHECK(got.data[0] == 7);
    CHECK(got.timestamp_ns > 0);
    CHECK(!readable(b->fd()));  // drained
    CHECK(!b->receive(got).value());
    CHECK(!a->receive(got).value());
    CHECK(!other->receive(got).value());
    CHECK(a->counters().tx_frames == 1);
    CHECK(b->counters().rx_frames == 1);
}

TEST_CASE("filters select by id and width; overflow is counted, never silent") {
    auto tx = LoopbackBus::open("test-bus-3").value();
    auto rx = LoopbackBus::open("test-bus-3", LoopbackSettings{.queue_capacity = 2}).value();
    const std::array filters{CanFilter{0x100, 0x700, false}};
    REQUIRE(rx->set_filters(filters));
    tx->send(data_frame(0x123, 1));
    tx->send(data_frame(0x223, 2));  // filtered out
    CanFrame ext = data_frame(0x123, 3);
    ext.extended = true;  // same number, other width: filtered out
    tx->send(ext);
    tx->send(data_frame(0x1FF, 4));
    tx->send(data_frame(0x100, 5));  // queue of 2 is full: dropped and counted
    CHECK(rx->counters().rx_dropped == 1);
    CanFrame got;
    REQUIRE(rx->receive(got).value());
    CHECK(got.data[0] == 1);
    REQUIRE(rx->receive(got).value());
    CHECK(got.data[0] == 4);
    CHECK(!rx->receive(got).value());
}

TEST_CASE("error frames drive the bus state and are counted, not delivered as data") {
    auto tx = LoopbackBus::open("test-bus-4").value();
    auto rx = LoopbackBus::open("test-bus-4").value();
    CanFrame passive;
    passive.error = true;
    passive.id = err::kController;
    passive.len = 8;
    passive.data[1] = err::kCrtlRxPassive;
    tx->send(passive);
    CanFrame off;
    off.error = true;
    off.id = err::kBusOff;
    off.len = 8;
    tx->send(off);
    CanFrame got;
    CHECK(!rx->receive(got).value());
    CHECK(rx->state() == BusState::bus_off);
    CHECK(rx->counters().errors.error_passive == 1);
    CHECK(rx->counters().errors.bus_off == 1);
    CanFrame restarted;
    restarted.error = true;
    restarted.id = err::kRestarted;
    restarted.len = 8;
    tx->send(restarted);
    CHECK(!rx->receive(got).value());
    CHECK(rx->state() == BusState::error_active);
    CHECK(rx->counters().errors.restarts == 1);
    CHECK(rx->counters().errors.error_frames == 3);
}

TEST_CASE("invalid frames are refused") {
    auto tx = LoopbackBus::open("test-bus-5").value();
    CanFrame f = data_frame(0x800, 0);  // 12 bits on an 11-bit id
    CHECK(tx->send(f).error().code == CanErrc::invalid_frame);
    f.id = 1;
    f.fd = true;
    f.len = 9;  // not an FD length
    CHECK(tx->send(f).error().code == CanErrc::invalid_frame);
}
