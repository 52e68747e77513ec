#include "drivers/can/error_frame.hpp"

namespace hilgate::can {

std::string_view to_string(BusState s) {
    switch (s) {
        case BusState::error_active:
            return "error-active";
        case BusState::error_warning:
            return "error-warning";
        case BusState::error_passive:
            return "error-passive";
        case BusState::bus_off:
            return "bus-off";
    }
    return "unknown";
}

namespace {
void enter(BusState next, BusState& state, ErrorCounters& c) {
    if (next == state) return;
    if (next == BusState::bus_off) ++c.bus_off;
    if (next == BusState::error_passive) ++c.error_passive;
    if (next == BusState::error_warning) ++c.error_warning;
    state = next;
}

void apply_controller(std::uint8_t bits, BusState& state, ErrorCounters& c) {
    if (bits & (err::kCrtlRxOverflow | err::kCrtlTxOverflow)) ++c.controller_overflow;
    if (bits & (err::kCrtlRxPassive | err::kCrtlTxPassive))
        enter(BusState::error_passive, state, c);
    else if (bits & (err::kCrtlRxWarning | err::kCrtlTxWarning))
        enter(BusState::error_warning, state, c);
    else if (bits & err::kCrtlActive)
        enter(BusState::error_active, state, c);
}
}  // namespace

void apply_error_frame(const CanFrame& frame, BusState& state, ErrorCounters& c) {
    const std::uint32_t cls = frame.id & err::kClassMask;
    ++c.error_frames;
    if (cls & err::kTxTimeout) ++c.tx_timeouts;
    if (cls & err::kLostArbitration) ++c.lost_arbitration;
    if (cls & err::kNoAck) ++c.no_ack;
    if (cls & (err::kProtocol | err::kBusError)) ++c.protocol_errors;
    if (frame.len > 1 && (cls & err::kController)) apply_controller(frame.data[1], state, c);
    if (cls & err::kCounters && frame.len >= 8) {
        c.tx_error_counter = frame.data[6];
        c.rx_error_counter = frame.data[7];
    }
    if (cls & err::kRestarted) {
        ++c.restarts;
        state = BusState::error_active;
    }
    if (cls & err::kBusOff) enter(BusState::bus_off, state, c);
}

}  // namespace hilgate::can
