// SocketCanBus on real vcan interfaces. On a kernel without CAN (this development machine) only the fallback
// is checked; tests/vm runs this binary inside the VM with HILGATE_REQUIRE_CAN=1, where every case must run.
#include <doctest/doctest.h>
#include <poll.h>
#include <unistd.h>

#include <cstdlib>
#include <ctime>
#include <fstream>
#include <vector>

#include "drivers/socketcan/socketcan_bus.hpp"

using namespace hilgate::can;

namespace {
bool require_can() {
    return std::getenv("HILGATE_REQUIRE_CAN") != nullptr;
}

// True when the case may run; fails the case when CAN is required but absent.
bool have_vcan() {
    if (kernel_has_can()) return true;
    REQUIRE_MESSAGE(!require_can(), "HILGATE_REQUIRE_CAN is set but socket(AF_CAN) fails");
    return false;
}

bool wait_readable(int fd) {
    pollfd p{fd, POLLIN, 0};
    return ::poll(&p, 1, 2000) == 1;
}

std::int64_t now_ns() {
    timespec t;
    clock_gettime(CLOCK_REALTIME, &t);
    return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}
}  // namespace

TEST_CASE("without CAN in the kernel, open says unavailable instead of failing obscurely") {
    if (kernel_has_can()) {
        CHECK(SocketCanBus::open("no-such-can9").error().code == CanErrc::unavailable);
        return;
    }
    CHECK(!require_can());
    const auto bus = SocketCanBus::open("vcan0");
    REQUIRE(!bus);
    CHECK(bus.error().code == CanErrc::unavailable);
}

TEST_CASE("classic, extended, remote and FD frames cross vcan with a kernel timestamp") {
    if (!have_vcan()) return;
    auto tx = SocketCanBus::open("vcan0").value();
    auto rx = SocketCanBus::open("vcan0").value();
    REQUIRE(rx->fd_enabled());
    CanFrame classic;
    classic.id = 0x13B;
    classic.len = 8;
    classic.data = {0x0A, 0x02, 0x00, 0x07, 0x42, 0x4E, 0x00, 0x00};
    CanFrame ext;
    ext.id = 0x1ABCDEF0;
    ext.extended = true;
    ext.len = 2;
    ext.data[0] = 0xAA;
    CanFrame rtr;
    rtr.id = 0x321;
    rtr.rtr = true;
    rtr.len = 4;
    CanFrame fd;
    fd.id = 0x7FF;
    fd.fd = true;
    fd.fd_flags = kFdBitRateSwitch;
    fd.len = 64;
    for (int i = 0; i < 64; ++i) fd.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i * 3);
    const std::int64_t before = now_ns();
    for (const auto* f : {&classic, &ext, &rtr, &fd}) REQUIRE(tx->send(*f));
    REQUIRE(wait_readable(rx->fd()));
    for (const auto* f : {&classic, &ext, &rtr, &fd}) {
        CanFrame got;
        REQUIRE(rx->receive(got).value());
        CHECK(same_on_wire(got, *f));
        CHECK(got.timestamp_ns >= before - 1'000'000);  // the kernel's clock, not zero or a monotonic value
        CHECK(got.timestamp_ns <= now_ns() + 1'000'000);
    }
    CanFrame none;
    CHECK(!rx->receive(none).value());
    CHECK(rx->counters().rx_frames == 4);
    CHECK(rx->counters().rx_sw_timestamps == 4);
    CHECK(tx->counters().tx_frames == 4);
    CanFrame own;
    CHECK(!tx->receive(own).value());  // no echo to the sender by default
}

TEST_CASE("kernel filters pass only the ids asked for") {
    if (!have_vcan()) return;
    auto tx = SocketCanBus::open("vcan1").value();
    auto rx = SocketCanBus::open("vcan1").value();
    const std::array filters{CanFilter{0x300, 0x7F0, false}, CanFilter{0x18FF0000, 0x1FFF0000, true}};
    REQUIRE(rx->set_filters(filters));
    for (std::uint32_t id : {0x305u, 0x315u, 0x30Fu}) {
        CanFrame f;
        f.id = id;
        REQUIRE(tx->send(f));
    }
    CanFrame e;
    e.extended = true;
    e.id = 0x18FF1234;
    REQUIRE(tx->send(e));
    e.id = 0x18FE1234;
    REQUIRE(tx->send(e));
    REQUIRE(wait_readable(rx->fd()));
    std::vector<std::uint32_t> got;
    CanFrame f;
    while (rx->receive(f).value()) got.push_back(f.id);
    CHECK(got == std::vector<std::uint32_t>{0x305, 0x30F, 0x18FF1234});
}

TEST_CASE("error frames on the bus drive the state and the counters") {
    if (!have_vcan()) return;
    // vcan carries a frame with CAN_ERR_FLAG like a controller's error report.
    auto tx = SocketCanBus::open("vcan2").value();
    auto rx = SocketCanBus::open("vcan2").value();
    CanFrame passive;
    passive.error = true;
    passive.id = err::kController | err::kCounters;
    passive.len = 8;
    passive.data[1] = err::kCrtlTxPassive;
    passive.data[6] = 130;
    passive.data[7] = 7;
    CanFrame off;
    off.error = true;
    off.id = err::kBusOff;
    off.len = 8;
    REQUIRE(tx->send(passive));
    REQUIRE(tx->send(off));
    CanFrame data;
    data.id = 0x100;
    REQUIRE(tx->send(data));
    REQUIRE(wait_readable(rx->fd()));
    CanFrame got;
    REQUIRE(rx->receive(got).value());
    CHECK(got.id == 0x100);  // error frames were consumed, not returned
    CHECK(rx->state() == BusState::bus_off);
    CHECK(rx->counters().errors.error_passive == 1);
    CHECK(rx->counters().errors.bus_off == 1);
    CHECK(rx->counters().errors.tx_error_counter == 130);
}

TEST_CASE("a burst larger than one recvmmsg batch arrives complete and in order") {
    if (!have_vcan()) return;
    auto tx = SocketCanBus::open("vcan3").value();
    auto rx = SocketCanBus::open("vcan3", SocketCanSettings{.receive_buffer_bytes = 1 << 20}).value();
    constexpr int kFrames = 200;
    for (int i = 0; i < kFrames; ++i) {
        CanFrame f;
        f.id = 0x200;
        f.len = 2;
        f.data[0] = static_cast<std::uint8_t>(i >> 8);
        f.data[1] = static_cast<std::uint8_t>(i & 0xFF);
        REQUIRE(tx->send(f));
    }
    int next = 0;
    while (next < kFrames && wait_readable(rx->fd())) {
        CanFrame f;
        while (rx->receive(f).value()) {
            CHECK((f.data[0] << 8 | f.data[1]) == next);
            ++next;
        }
    }
    CHECK(next == kFrames);
    CHECK(rx->counters().rx_dropped == 0);
    CHECK(rx->counters().rx_batches <
          static_cast<std::uint64_t>(kFrames));  // batched, not one call per frame
}

TEST_CASE(
    "a receive queue forced past rmem_max takes a burst the default queue drops; the drops are counted") {
    if (!have_vcan()) return;
    auto tx = SocketCanBus::open("vcan2").value();
    auto big = SocketCanBus::open("vcan2", SocketCanSettings{.receive_buffer_bytes = 8 << 20}).value();
    auto small = SocketCanBus::open("vcan2").value();
    if (::geteuid() == 0) {
        CHECK(big->receive_buffer_bytes() >= 8 << 20);  // SO_RCVBUFFORCE passed net.core.rmem_max
    } else {
        int rmem_max = 0;
        std::ifstream("/proc/sys/net/core/rmem_max") >> rmem_max;
        CHECK(big->receive_buffer_bytes() <= 2 * rmem_max);  // SO_RCVBUF is capped there
    }
    CHECK(small->receive_buffer_bytes() < 1 << 20);
    // ~900 bytes of queue per frame: the default ~200 kB holds a few hundred, 8 MB all of them.
    constexpr int kFrames = 4000;
    CanFrame f;
    f.id = 0x201;
    f.len = 1;
    for (int i = 0; i < kFrames; ++i) REQUIRE(tx->send(f));
    CanFrame got;
    for (auto* bus : {big.get(), small.get()})
        while (bus->receive(got).value()) {
        }
    // The kernel reports drops with the next queued frame: one more after the drain brings the count in.
    f.id = 0x202;
    REQUIRE(tx->send(f));
    for (auto* bus : {big.get(), small.get()}) {
        REQUIRE(wait_readable(bus->fd()));
        REQUIRE(bus->receive(got).value());
        CHECK(got.id == 0x202);
    }
    CHECK(big->counters().rx_frames == kFrames + 1);
    CHECK(big->counters().rx_dropped == 0);
    CHECK(small->counters().rx_dropped > 0);
    CHECK(small->counters().rx_frames + small->counters().rx_dropped == kFrames + 1);
}

TEST_CASE("send_batch sends more than one sendmmsg batch in order, and nothing when a frame is invalid") {
    if (!have_vcan()) return;
    auto tx = SocketCanBus::open("vcan1").value();
    auto rx = SocketCanBus::open("vcan1", SocketCanSettings{.receive_buffer_bytes = 1 << 20}).value();
    std::vector<CanFrame> frames(3 * SocketCanBus::kBatch + 5);
    for (std::size_t i = 0; i < frames.size(); ++i) {
        frames[i].id = 0x300 + static_cast<std::uint32_t>(i % 8);
        frames[i].len = 1;
        frames[i].data[0] = static_cast<std::uint8_t>(i);
    }
    frames[7].fd = true;  // FD frames and classic frames may share a batch
    frames[7].len = 12;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
    REQUIRE(tx->send_batch(frames, deadline).value() == frames.size());
    CHECK(tx->counters().tx_frames == frames.size());
    std::size_t next = 0;
    CanFrame got;
    while (next < frames.size() && wait_readable(rx->fd()))
        while (rx->receive(got).value()) {
            CHECK(got.id == frames[next].id);
            CHECK(got.data[0] == static_cast<std::uint8_t>(next));
            CHECK(got.fd == (next == 7));
            ++next;
        }
    CHECK(next == frames.size());
    frames[3].len = 9;  // not a classic DLC
    CHECK(tx->send_batch(frames, deadline).error().code == CanErrc::invalid_frame);
    CHECK(tx->counters().tx_frames == frames.size());  // nothing more went out
}

TEST_CASE("an FD frame on a classic-only socket setting is refused before the kernel") {
    if (!have_vcan()) return;
    auto tx = SocketCanBus::open("vcan0", SocketCanSettings{.fd = false}).value();
    CanFrame fd;
    fd.fd = true;
    fd.len = 12;
    CHECK(tx->send(fd).error().code == CanErrc::invalid_frame);
}
