// ModbusServer and ModbusPoller over real loopback sockets, checked with libmodbus as the independent peer.
#include <doctest/doctest.h>
#include <modbus/modbus.h>
#include <poll.h>

#include <cerrno>
#include <chrono>
#include <functional>
#include <thread>
#include <vector>

#include "drivers/libmodbus/poller.hpp"
#include "drivers/libmodbus/register_client.hpp"
#include "drivers/libmodbus/server.hpp"
#include "drivers/sched/placement.hpp"

using namespace hilgate::modbus;

namespace {

MapEntry reg(std::string name, Table table, std::uint16_t address, ValueType type,
             WordOrder order = WordOrder::abcd) {
    MapEntry e;
    e.name = std::move(name);
    e.table = table;
    e.address = address;
    e.type = type;
    e.order = order;
    return e;
}

std::vector<MapEntry> bench_map() {
    return {reg("alt", Table::holding, 0, ValueType::f32),
            reg("alt_cdab", Table::holding, 2, ValueType::f32, WordOrder::cdab),
            reg("setpoint", Table::holding, 4, ValueType::f32),
            reg("ready", Table::coil, 0, ValueType::boolean)};
}

struct Client {
    modbus_t* ctx;
    explicit Client(int port) : ctx(modbus_new_tcp("127.0.0.1", port)) {
        modbus_set_response_timeout(ctx, 0, 200000);
        REQUIRE(modbus_connect(ctx) == 0);
    }
    ~Client() {
        modbus_close(ctx);
        modbus_free(ctx);
    }
};

// Waits (bounded, not timed) until `done` holds for a drained result.
bool drain_until(ModbusPoller& poller, const std::function<bool(const PollResult&)>& done) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    bool hit = false;
    while (!hit && std::chrono::steady_clock::now() < give_up) {
        pollfd p{poller.fd(), POLLIN, 0};
        ::poll(&p, 1, 100);
        poller.drain([&](const PollResult& r) { hit = hit || done(r); });
    }
    return hit;
}

}  // namespace

TEST_CASE("the TCP server serves values set through the map in their word order") {
    ModbusServer server(bench_map());
    REQUIRE(server.start_tcp({.bind = "127.0.0.1", .port = 0}));
    REQUIRE(server.set("alt", 123456.0));
    REQUIRE(server.set("alt_cdab", 123456.0));
    REQUIRE(server.set("ready", 1));
    CHECK(server.set("nope", 1).error() == SetError::unknown_name);
    Client c(server.tcp_port());
    std::uint16_t regs[4] = {};
    REQUIRE(modbus_read_registers(c.ctx, 0, 4, regs) == 4);
    CHECK(regs[0] == 0x47F1);
    CHECK(regs[1] == 0x2000);
    CHECK(regs[2] == 0x2000);
    CHECK(regs[3] == 0x47F1);
    std::uint8_t bit = 0;
    REQUIRE(modbus_read_bits(c.ctx, 0, 1, &bit) == 1);
    CHECK(bit == 1);
    CHECK(modbus_read_registers(c.ctx, 6, 1, regs) == -1);
    CHECK(errno == EMBXILADD);
}

TEST_CASE("client writes come back to the bridge through written_fd") {
    ModbusServer server(bench_map());
    REQUIRE(server.start_tcp({.bind = "127.0.0.1", .port = 0}));
    Client c(server.tcp_port());
    const std::uint16_t value[2] = {0x4229, 0x0000};  // 42.25f
    REQUIRE(modbus_write_registers(c.ctx, 4, 2, value) == 2);
    pollfd p{server.written_fd(), POLLIN, 0};
    REQUIRE(::poll(&p, 1, 5000) == 1);
    std::vector<std::pair<std::string, double>> got;
    server.drain_written([&](const MapEntry& e, double v) { got.emplace_back(e.name, v); });
    REQUIRE(got.size() == 1);
    CHECK(got[0].first == "setpoint");
    CHECK(got[0].second == 42.25);
    CHECK(server.get("setpoint").value() == 42.25);
}

TEST_CASE("faults: chosen exception, no response, frozen values") {
    ModbusServer server(bench_map());
    REQUIRE(server.start_tcp({.bind = "127.0.0.1", .port = 0}));
    REQUIRE(server.set("alt", 1.0));
    Client c(server.tcp_port());
    std::uint16_t regs[2] = {};
    server.set_faults({.exception_code = 6});
    CHECK(modbus_read_registers(c.ctx, 0, 2, regs) == -1);
    CHECK(errno == EMBXSBUSY);
    server.set_faults({.no_response = true});
    CHECK(modbus_read_registers(c.ctx, 0, 2, regs) == -1);
    CHECK(errno == ETIMEDOUT);
    server.set_faults({.frozen = true});
    modbus_flush(c.ctx);
    REQUIRE(server.set("alt", 2.0));
    REQUIRE(modbus_read_registers(c.ctx, 0, 2, regs) == 2);
    CHECK(regs[0] == 0x3F80);  // still 1.0f
    server.set_faults({});
    REQUIRE(server.set("alt", 2.0));
    REQUIRE(modbus_read_registers(c.ctx, 0, 2, regs) == 2);
    CHECK(regs[0] == 0x4000);  // 2.0f
    const auto counters = server.counters();
    CHECK(counters.exceptions >= 1);
    CHECK(counters.swallowed == 1);
}

TEST_CASE("the poller decodes blocks, marks a silent device stale and recovers it, and writes") {
    ModbusServer server(bench_map());
    REQUIRE(server.start_tcp({.bind = "127.0.0.1", .port = 0}));
    REQUIRE(server.set("alt", 123456.0));
    REQUIRE(server.set("alt_cdab", -5.5));
    ModbusPoller poller;
    DeviceSettings d;
    d.name = "ats";
    d.link = TcpEndpoint{"127.0.0.1", server.tcp_port()};
    d.period_ms = 20;
    d.response_timeout_ms = 50;
    d.retries = 0;
    d.stale_after = 2;
    d.backoff_min_ms = 20;
    d.backoff_max_ms = 40;
    d.map = bench_map();
    const auto id = poller.add_device(d);
    REQUIRE(id);
    poller.start();
    double alt = 0, alt_cdab = 0;
    CHECK(drain_until(poller, [&](const PollResult& r) {
        if (r.status != Status::ok) return false;
        if (r.name == "alt") alt = r.value;
        if (r.name == "alt_cdab") alt_cdab = r.value;
        return alt != 0 && alt_cdab != 0;
    }));
    CHECK(alt == 123456.0);
    CHECK(alt_cdab == -5.5);
    server.set_faults({.no_response = true});
    CHECK(drain_until(poller, [](const PollResult& r) { return r.status == Status::stale; }));
    CHECK(poller.counters(*id).stale);
    server.set_faults({});
    CHECK(drain_until(poller, [](const PollResult& r) { return r.status == Status::ok; }));
    REQUIRE(poller.write(*id, "setpoint", 7.5));
    CHECK(drain_until(poller, [&](const PollResult& r) { return r.name == "setpoint" && r.value == 7.5; }));
    CHECK(server.get("setpoint").value() == 7.5);
    CHECK(!poller.write(*id, "nope", 1.0));
    poller.stop();
    const auto c = poller.counters(*id);
    CHECK(c.timeouts >= 2);
    CHECK(c.reconnects >= 1);
    CHECK(c.writes_ok == 1);
    CHECK(!c.stale);
}

TEST_CASE(
    "a device's realtime_priority puts its worker at SCHED_FIFO where permitted, and says when it was not") {
    bool permitted = false;  // what this process may do, found on a thread of its own
    std::thread([&] { permitted = hilgate::sched::set_fifo_priority(20).has_value(); }).join();
    ModbusServer server(bench_map());
    REQUIRE(server.start_tcp({.bind = "127.0.0.1", .port = 0}));
    for (const int priority : {0, 20}) {
        ModbusPoller poller;
        DeviceSettings d;
        d.name = "ats";
        d.link = TcpEndpoint{"127.0.0.1", server.tcp_port()};
        d.period_ms = 20;
        d.realtime_priority = priority;
        d.map = bench_map();
        const auto id = poller.add_device(d);
        REQUIRE(id);
        poller.start();
        CHECK(drain_until(poller, [](const PollResult& r) { return r.status == Status::ok; }));
        poller.stop();
        INFO("realtime_priority " << priority << ", SCHED_FIFO permitted: " << permitted);
        CHECK(poller.counters(*id).realtime == (priority > 0 && permitted));
    }
}

TEST_CASE("the blocking register client reads and writes entries and classifies each failure") {
    ModbusServer server(bench_map());
    REQUIRE(server.start_tcp({.bind = "127.0.0.1", .port = 0}));
    REQUIRE(server.set("alt_cdab", 1234.5));
    auto client = RegisterClient::connect(TcpEndpoint{"127.0.0.1", server.tcp_port()}, 1, std::chrono::milliseconds(300));
    REQUIRE(client);
    CHECK(client->read(reg("", Table::holding, 2, ValueType::f32, WordOrder::cdab)).value() == 1234.5);
    // Read in the wrong word order, the same registers are another number: the order is honoured.
    CHECK(client->read(reg("", Table::holding, 2, ValueType::f32)).value() != 1234.5);
    REQUIRE(client->write(reg("", Table::holding, 4, ValueType::f32), 42.25));
    CHECK(server.get("setpoint").value() == 42.25);
    REQUIRE(client->write(reg("", Table::coil, 0, ValueType::boolean), 1));
    CHECK(server.get("ready").value() == 1);
    const auto beyond = client->read(reg("", Table::holding, 6, ValueType::u16));
    REQUIRE(!beyond);
    CHECK(beyond.error().kind == Failure::exception);
    CHECK(beyond.error().message.find("holding:6") != std::string::npos);
    const auto too_big = client->write(reg("", Table::holding, 4, ValueType::u16), 70000);
    REQUIRE(!too_big);
    CHECK(too_big.error().kind == Failure::other);
    server.set_faults({.no_response = true});
    const auto silent = client->read(reg("", Table::holding, 0, ValueType::f32));
    REQUIRE(!silent);
    CHECK(silent.error().kind == Failure::timeout);
    server.set_faults({});
    CHECK(client->read(reg("", Table::holding, 2, ValueType::f32, WordOrder::cdab)).value() == 1234.5);
    server.stop();
    const auto gone = RegisterClient::connect(TcpEndpoint{"127.0.0.1", server.tcp_port()}, 1, std::chrono::milliseconds(300));
    REQUIRE(!gone);
    CHECK(gone.error().kind == Failure::link_down);
}
