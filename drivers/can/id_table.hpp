#pragma once
// The per-identifier view of a CAN bus behind `hilgate monitor can`: count, rate, DLC, last payload, the last
// decoded values (CANaerospace and/or a DBC signal map) and the message-code errors. Pure; fed frames.
#include <cstdint>
#include <map>
#include <vector>

#include "drivers/can/canaerospace.hpp"
#include "drivers/can/signal_map.hpp"

namespace hilgate::can {

struct IdRow {
    std::uint32_t id = 0;
    bool extended = false;
    std::uint64_t count = 0;
    double rate_hz = 0;  // over the last refresh interval
    CanFrame last;       // last frame, with its timestamp
    // CANaerospace (when enabled and the frame parsed)
    bool canas_valid = false;
    canas::Message canas_message;
    std::optional<canas::Value> canas_value;
    const canas::Parameter* parameter = nullptr;
    std::uint64_t canas_lost = 0, canas_repeated = 0, decode_errors = 0;
    // DBC signal map
    const MessageDef* message = nullptr;
    std::vector<SignalValue> signals;  // sized once when the id is first seen

    std::uint64_t count_at_refresh = 0;
};

class IdTable {
  public:
    IdTable(const SignalMap* signal_map, bool canaerospace) : map_(signal_map), canaerospace_(canaerospace) {}
    void add(const CanFrame& frame);
    // Computes each row's rate over the time since the previous refresh.
    void refresh(std::int64_t now_ns);
    // Rows ordered by (extended, id).
    const std::map<std::uint64_t, IdRow>& rows() const { return rows_; }
    std::uint64_t frames() const { return frames_; }

  private:
    const SignalMap* map_;
    bool canaerospace_;
    canas::MessageCodeChecker checker_;
    std::map<std::uint64_t, IdRow> rows_;
    std::int64_t last_refresh_ns_ = 0;
    std::uint64_t frames_ = 0;
};

}  // namespace hilgate::can
