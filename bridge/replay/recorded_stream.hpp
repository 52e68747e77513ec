#pragma once
// How a recorded sample becomes a Measurement again. The record keeps the SI value and the raw bus word; the
// bus encoding of the parameter's source (resolution, SSM meanings, parity, the stream's intervals) comes
// from the configuration, resolved as the ports resolve it: ARINC-429 from the label database, CAN and
// Modbus-client intervals from the live port's own bind_input (on a port that opens nothing), their
// resolution as the port computes it. Pure after construction.
#include <cstdint>
#include <optional>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/can_port.hpp"
#include "bridge/engine/channel.hpp"
#include "drivers/arinc429/label_db.hpp"

namespace hilgate::replay {

struct RecordedSample {
    std::uint32_t parameter;  // index into BridgeConfig::parameters
    double t_capture_s;
    double measured;  // SI, as the port decoded it
    std::uint32_t raw;
    std::int64_t t_publish_ns;  // when the live run republished it (kept: the replayed row is that sample)
    std::uint8_t health;        // validate::Health the live run gave it (replay compares)
    // The model time the live run decided it at (samples.t_decided_s; records before it: the capture time).
    double t_decided_s = 0;
};

struct StreamEncoding {
    const a429::LabelDef* label = nullptr;  // ARINC-429 sources; null: the raw value carries no status
    double quantum_si = 0;                  // Measurement::quantum: one count of an integer on the bus, in SI
    double min_interval_s = 0, max_interval_s = 0;
    // A polled source (Modbus client): its register follows the model every tick and is read every poll_s
    // (simulation seconds); 0 for a pushed stream.
    double poll_s = 0;
    // CANaerospace sources: status and resolution as the live port gives a frame of the binding's type. The
    // sample row keeps the payload, not the data type: NaN is NODATA or ERROR as the raw word says
    // (engine::no_value_raw), a frame of another type (type_mismatches) has the binding's resolution. DBC
    // signals have no status: quantum_si (one count of the signal) is all.
    std::optional<engine::CanBinding> can = std::nullopt;
};

class RecordedStreams {
  public:
    // Throws ConfigError (file:line) when a source binding does not resolve, as `hilgate check` would.
    explicit RecordedStreams(const config::BridgeConfig& config);
    engine::Measurement measurement(const RecordedSample& s) const;
    const StreamEncoding& encoding(std::size_t parameter) const { return encodings_[parameter]; }

  private:
    std::vector<a429::LabelDb> dbs_;  // per a429 bus with its own labels file (index by bus)
    std::vector<StreamEncoding> encodings_;
};

}  // namespace hilgate::replay
