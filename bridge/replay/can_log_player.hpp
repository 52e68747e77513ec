#pragma once
// Plays a can-utils log (candump -l, hilgate export --candump, any tool's recording) onto CAN buses with the
// log's timing scaled by `speed`, or back to back. Pure over the CanBus interface and an injected wait, so it
// runs against the loopback bus and a virtual clock in tests; the shell gives it SocketCAN and the real clock.
#include <cstdint>
#include <functional>
#include <istream>
#include <string>
#include <vector>

#include "drivers/can/bus.hpp"

namespace hilgate::replay {

struct CanRoute {
    std::string log_interface;  // the IFACE column of the log; "" matches every interface not routed elsewhere
    can::CanBus* bus = nullptr;
};

struct PlayCounters {
    std::uint64_t lines = 0;
    std::uint64_t frames_sent = 0;
    std::uint64_t comments = 0;     // lines that are not frames (canplayer skips them too)
    std::uint64_t bad_lines = 0;    // lines that start like a frame and do not parse: skipped, counted
    std::uint64_t unrouted = 0;     // frames of an interface no route names
    std::uint64_t send_errors = 0;  // the bus refused the frame (queue full, invalid for the bus)
    std::uint64_t first_bad_line = 0;  // 1-based, 0 when none
};

class CanLogPlayer {
public:
    // `wait_until(s)`: return when `s` seconds have passed since play() started (the shell sleeps).
    using Wait = std::function<void(double)>;
    CanLogPlayer(std::vector<CanRoute> routes, Wait wait) : routes_(std::move(routes)), wait_(std::move(wait)) {}

    // speed > 0: the log's gaps divided by speed; speed <= 0: back to back.
    PlayCounters play(std::istream& log, double speed);

private:
    can::CanBus* route(std::string_view interface) const;
    std::vector<CanRoute> routes_;
    Wait wait_;
};

}  // namespace hilgate::replay
