#pragma once
// The emulated sensors of a bench as their bound buses would deliver them, without the buses: the engine's
// emulation schedule (a pushed stream every half-way between the label's min and max interval, phased by
// parameter; a polled register set every tick and read every poll period) and each value encoded and decoded
// as the port does (ARINC-429 BNR/BCD resolution and SSM, CANaerospace types, register counts), as the
// recorded samples replay feeds to the same validation.
#include <cstdint>
#include <optional>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/bus_port.hpp"
#include "bridge/replay/recorded_stream.hpp"
#include "drivers/units.hpp"

namespace hilgate::campaign {

struct EmulatedStream {
    std::size_t parameter = 0;
    double emulate_period_s = 0;  // 0: every model tick (a polled register follows the model)
    double deliver_period_s = 0;  // how often the bridge receives it: the word's period or the poll period
    double next_emulate_s = 0, next_deliver_s = 0;
    units::Conversion unit;  // ARINC-429: the label's unit
    unsigned sdi = 0;
    std::uint16_t can_id = 0;
};

class EmulatedStreams {
  public:
    // Throws ConfigError at the binding when a validated parameter is not on an emulated bus (a cell judged
    // in-process has nothing else to read).
    EmulatedStreams(const config::BridgeConfig& config, const replay::RecordedStreams& encodings);
    std::vector<EmulatedStream>& streams() { return streams_; }
    // The sample the bridge would decode from what the emulated device sends for value_si at t_s; empty when
    // nothing arrives (dropped word, value out of the label's range).
    std::optional<replay::RecordedSample> sample(const EmulatedStream& s, double t_s, double value_si,
                                                 const engine::WordFault& fault) const;

  private:
    const replay::RecordedStreams* encodings_;
    std::vector<EmulatedStream> streams_;
};

}  // namespace hilgate::campaign
