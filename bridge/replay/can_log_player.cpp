#include "bridge/replay/can_log_player.hpp"

#include "drivers/can/candump_log.hpp"

namespace hilgate::replay {

can::CanBus* CanLogPlayer::route(std::string_view interface) const {
    can::CanBus* fallback = nullptr;
    for (const auto& r : routes_) {
        if (r.log_interface == interface) return r.bus;
        if (r.log_interface.empty()) fallback = r.bus;
    }
    return fallback;
}

PlayCounters CanLogPlayer::play(std::istream& log, double speed) {
    PlayCounters c;
    std::int64_t first_ns = -1;
    for (std::string line; std::getline(log, line);) {
        ++c.lines;
        const auto parsed = can::parse_log_line(line);
        if (!parsed) {
            ++c.bad_lines;
            if (!c.first_bad_line) c.first_bad_line = c.lines;
            continue;
        }
        if (!parsed->has_value()) {
            ++c.comments;
            continue;
        }
        const auto& record = **parsed;
        can::CanBus* bus = route(record.interface);
        if (!bus) {
            ++c.unrouted;
            continue;
        }
        if (first_ns < 0) first_ns = record.frame.timestamp_ns;
        if (speed > 0) wait_(static_cast<double>(record.frame.timestamp_ns - first_ns) * 1e-9 / speed);
        if (bus->send(record.frame)) ++c.frames_sent;
        else ++c.send_errors;
    }
    return c;
}

}  // namespace hilgate::replay
