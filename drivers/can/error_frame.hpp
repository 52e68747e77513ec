#pragma once
// SocketCAN error frames decoded into bus state and counters. The class and controller bits are the kernel's
// ABI (linux/can/error.h); they are repeated here so this stays pure, and checked against the header in
// drivers/socketcan/.
#include <cstdint>
#include <string_view>

#include "drivers/can/frame.hpp"

namespace hilgate::can {

namespace err {
inline constexpr std::uint32_t kFlag = 0x20000000u;  // CAN_ERR_FLAG in can_id
inline constexpr std::uint32_t kTxTimeout = 0x001, kLostArbitration = 0x002, kController = 0x004,
                               kProtocol = 0x008, kTransceiver = 0x010, kNoAck = 0x020, kBusOff = 0x040,
                               kBusError = 0x080, kRestarted = 0x100, kCounters = 0x200;
inline constexpr std::uint32_t kClassMask = 0x1FFFFFFFu;
// data[1] when kController is set
inline constexpr std::uint8_t kCrtlRxOverflow = 0x01, kCrtlTxOverflow = 0x02, kCrtlRxWarning = 0x04,
                              kCrtlTxWarning = 0x08, kCrtlRxPassive = 0x10, kCrtlTxPassive = 0x20,
                              kCrtlActive = 0x40;
}  // namespace err

enum class BusState : std::uint8_t { error_active, error_warning, error_passive, bus_off };
std::string_view to_string(BusState s);

struct ErrorCounters {
    std::uint64_t error_frames = 0;
    std::uint64_t bus_off = 0;              // transitions into bus-off
    std::uint64_t error_passive = 0;        // transitions into error-passive
    std::uint64_t error_warning = 0;        // transitions into error-warning
    std::uint64_t restarts = 0;             // controller restarted after bus-off
    std::uint64_t controller_overflow = 0;  // controller FIFO overflow (frames lost in hardware)
    std::uint64_t protocol_errors = 0;      // bit/stuff/form/CRC errors
    std::uint64_t no_ack = 0;
    std::uint64_t lost_arbitration = 0;
    std::uint64_t tx_timeouts = 0;
    std::uint8_t tx_error_counter = 0;  // last TEC/REC the controller reported
    std::uint8_t rx_error_counter = 0;
};

// Applies one error frame (frame.error set, frame.id holding the class bits) to `state` and `counters`.
void apply_error_frame(const CanFrame& frame, BusState& state, ErrorCounters& counters);

}  // namespace hilgate::can
