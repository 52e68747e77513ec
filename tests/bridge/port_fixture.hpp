#pragma once
// What the bus-port tests share: a PortHost that keeps what a port hands it, a free TCP port, an event loop
// run until a condition, and a CANaerospace frame written by hand.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "bridge/engine/bus_port.hpp"
#include "bridge/engine/event_loop.hpp"
#include "drivers/can/frame.hpp"

namespace hilgate::engine::test {

struct RecordingHost final : PortHost {
    double clock_s() const override { return now_s; }
    double speed() const override { return 1.0; }
    void on_measurement(std::size_t parameter, const Measurement& m) override {
        parameters.push_back(parameter);
        measurements.push_back(m);
    }
    bool wants_frames() const override { return want_frames; }
    void on_frame(const FrameRecord& f) override { frames.push_back(f); }
    void on_event(std::string_view name) override { events.emplace_back(name); }
    double now_s = 5.0;
    bool want_frames = false;  // a recorder would be attached: ports fill FrameRecords
    std::vector<std::size_t> parameters;
    std::vector<Measurement> measurements;
    std::vector<FrameRecord> frames;
    std::vector<std::string> events;
};

// A TCP port nothing listens on now (the kernel picks it), so parallel tests do not collide.
inline int free_tcp_port() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    ::close(fd);
    return ntohs(a.sin_port);
}

// Runs a loop until `done` or about one second.
template <class F>
void run_until(EventLoop& loop, F done) {
    int ticks = 0;
    loop.every(5'000'000, [&](std::uint64_t) {
        if (done() || ++ticks > 200) loop.stop();
    });
    loop.run();
}

// A CANaerospace frame: node id, data type, service code 0, message code, then the data bytes.
inline can::CanFrame canas_frame(std::uint16_t id, std::uint8_t node, std::uint8_t type, std::uint8_t code,
                                 std::initializer_list<std::uint8_t> data) {
    can::CanFrame f;
    f.id = id;
    f.len = static_cast<std::uint8_t>(4 + data.size());
    f.data[0] = node;
    f.data[1] = type;
    f.data[2] = 0;
    f.data[3] = code;
    std::size_t i = 4;
    for (auto d : data) f.data[i++] = d;
    return f;
}

}  // namespace hilgate::engine::test
