#pragma once
// Bus-level faults: declared here with the shared activation, applied by the bus encoders (ARINC-429 SSM and
// parity, frame rate, dropped or delayed frames, Modbus exception replies).
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include "models/faults/activation.hpp"

namespace hilgate::models {

struct SsmForcing {
    std::uint8_t ssm = 0;  // the 2-bit SSM code to force (ARINC 429: 0 failure warning ... 3 normal for BNR)
};
struct ParityCorruption {
    double probability = 1.0;  // per word
};
struct RateChange {
    double factor = 1.0;  // transmit interval multiplied by 1/factor (0.5 = half rate)
};
struct FrameDrop {
    double probability = 1.0;  // per frame
};
struct FrameDelay {
    double delay_s = 0.0;
};
struct ModbusException {
    std::uint8_t code = 4;  // exception code in the reply (4 = server device failure)
};

using BusFaultKind =
    std::variant<SsmForcing, ParityCorruption, RateChange, FrameDrop, FrameDelay, ModbusException>;
std::string_view bus_fault_name(const BusFaultKind& kind);

struct BusFault {
    std::string target;  // what the encoder matches: a bus/label/parameter name chosen by the bridge config
    BusFaultKind kind;
    Activation activation;
};

}  // namespace hilgate::models
