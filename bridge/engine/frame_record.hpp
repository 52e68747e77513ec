#pragma once
// The raw frame the engine hands its observers (the recorder keeps every one). Standard library only: the
// record's pure codecs and their fuzz target use it without the engine.
#include <cstdint>

namespace hilgate::engine {

// One raw frame as it crossed a bus: an ARINC-429 word (id = label, 4 data bytes, the word little-endian) or
// a CAN frame (id with CanFrame's flag bits, up to 64 data bytes). Fixed size: copied into queues as is.
enum class FrameKind : std::uint8_t { a429_word, can_frame };
enum class FrameDirection : std::uint8_t { in, out };
struct FrameRecord {
    std::uint16_t bus;  // index into BridgeConfig::buses
    FrameKind kind;
    FrameDirection direction;
    std::uint8_t len;           // data bytes used
    std::uint8_t flags;         // CAN: bit 0 FD, bit 1 BRS, bit 2 remote, bit 3 error frame; ARINC: channel
    std::uint32_t id;           // CAN identifier (29 bits when extended; bit 31 set = extended), ARINC label
    double t_capture_s;         // run (simulation) seconds
    std::int64_t t_capture_ns;  // CLOCK_REALTIME of capture (kernel timestamp when the bus has one)
    std::uint8_t data[64];
};

}  // namespace hilgate::engine
