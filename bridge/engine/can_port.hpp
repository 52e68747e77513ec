#pragma once
// A CAN bus as the bridge sees it (kind = "can"): CANaerospace frames, or signals of a DBC file's messages
// (dbc = "sensors.dbc"), in -> bound parameters, decisions -> the same frames out. The transport is a
// SocketCAN interface, or the in-process loopback on machines without CAN (`fallback = "loopback"`, with a
// one-line notice). On an emulated bus a second node on the same bus plays the sensors; with readback a third
// node reads the republished frames as a system under test.
//
// Status on the bus: a value that is not usable goes out as NODATA (no computed data) or ERROR (failure
// warning), the CANaerospace types for "no value" and "failed"; the receiving side maps them back. A DBC
// signal has no status: a value that is not normal is withheld (counted), the system under test sees it stop.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "bridge/engine/bus_port.hpp"
#include "drivers/can/bus.hpp"
#include "drivers/can/canaerospace.hpp"
#include "drivers/can/signal_map.hpp"
#include "drivers/units.hpp"

namespace hilgate::engine {

struct CanPortCounters {
    std::uint64_t frames_in = 0;
    std::uint64_t unknown_ids = 0;  // frames whose id no parameter is bound to (filters keep these rare)
    // bound ids whose payload does not decode: not CANaerospace of a numeric type; DBC: shorter than a signal
    // it carries (or its multiplexor) needs
    std::uint64_t decode_errors = 0;
    std::uint64_t type_mismatches = 0;     // decoded, but of another data type than the binding's
    std::uint64_t lost = 0, repeated = 0;  // message-code sequence errors on bound ids
    std::uint64_t frames_out = 0;
    std::uint64_t out_of_range = 0;  // values the data type cannot carry (not sent, counted)
    std::uint64_t send_errors = 0;
    std::uint64_t withheld = 0;  // DBC signals not sent: the decision was not normal and DBC has no status
    std::uint64_t emulated_out = 0;
    std::uint64_t receive_errors = 0;
    // what a system under test reading the republished frames sees (readback = true)
    std::uint64_t readback_frames = 0, readback_normal = 0, readback_flagged = 0;
};

// A DBC signal a binding names: the message (index into the bus's signal map) and the signal in it.
struct DbcSignalRef {
    std::uint16_t message = 0;
    std::uint16_t signal = 0;
    double quantum_si = 0;  // one count of the signal in SI (Measurement::quantum)
};

// A CAN binding read from its keys: CANaerospace (id or standard name, data type, unit) or a DBC signal
// (message by name or id, signal; the DBC's unit unless unit = overrides). Either way the bus unit must
// convert to the parameter's SI unit. Errors name the binding's line.
struct CanBinding {
    std::uint16_t id = 0;  // CANaerospace only
    canas::DataType type = canas::DataType::float_;
    units::Conversion unit;           // bus unit <-> SI
    std::optional<DbcSignalRef> dbc;  // set: a DBC signal, id and type unused
};
CanBinding read_can_binding(const config::Binding& b, const config::ParameterConfig& p, bool input,
                            const can::SignalMap* dbc);

// What a received frame's CANaerospace data type makes of its measurement, live and in replay alike: NODATA
// and ERROR are not valid (ERROR declares a failure); a value's resolution is none for FLOAT, one count
// otherwise.
void apply_data_type(Measurement& m, canas::DataType type, const units::Conversion& unit);
// Measurement::raw of a frame without a value (NODATA, ERROR): the data type in the top byte, ERROR's error
// code in the low 24 bits, so a recorded sample keeps what the payload alone cannot say; no_value_type reads
// it back.
std::uint32_t no_value_raw(const canas::Message& message);
canas::DataType no_value_type(std::uint32_t raw);

class CanPort final : public BusPort {
  public:
    // Bus keys: interface ("vcan0", "can0"), fallback ("none" | "loopback"), node_id (1..255, the bridge's
    // node id in the frames it sends), receive_buffer_bytes. With open_devices false nothing is opened.
    CanPort(const config::BusConfig& bus, std::uint16_t index, bool open_devices);
    ~CanPort() override;

    // Bus keys: also dbc (a DBC file, relative to the configuration file the bus is in).
    // Binding keys: id (CANaerospace identifier) or name (its standard name, "body_pitch_angle"), type
    // (FLOAT by default; SHORT, LONG, ...), unit (on the bus; the standard table's by default); or message
    // (DBC name or id) and signal; sources also min_interval_ms / max_interval_ms.
    Intervals bind_input(std::size_t parameter, const config::ParameterConfig& p,
                         const config::Binding& b) override;
    void bind_output(std::size_t parameter, const config::ParameterConfig& p,
                     const config::Binding& b) override;
    void start() override;
    void attach(EventLoop& loop, PortHost& host) override;
    void publish(std::size_t parameter, const Decision& d, validate::Health health) override;
    void emulate(std::size_t parameter, double t_s, double value_si, const WordFault& fault) override;
    std::uint64_t in_flight() const override {
        return counters_.emulated_out - std::min(counters_.emulated_out, counters_.frames_in);
    }
    std::string describe() const override;
    void counters(std::vector<NamedCounter>& out) const override;

    const CanPortCounters& counters() const { return counters_; }
    const CanBinding* input_binding(std::size_t parameter) const;  // null: not a source on this bus
    bool on_loopback() const { return loopback_; }

  private:
    struct Bound : CanBinding {
        std::size_t parameter;
        std::size_t message = 0;  // DBC: index into dbc_in_ (sources) or dbc_out_ (outputs)
    };
    // A DBC message some sources are bound to: the decode buffer and, on an emulated bus, the far end's
    // frame.
    struct DbcIn {
        const can::MessageDef* def;
        std::vector<std::size_t> bound;        // into inputs_
        std::vector<can::SignalValue> values;  // one per signal of the message
        std::optional<std::size_t> lead;  // emulation: the non-multiplexed signal whose model step sends it
        can::CanFrame image;
        double emulated_at_s = 0;
    };
    struct DbcOut {
        const can::MessageDef* def;
        can::CanFrame image;  // the other signals keep their last value (zero before)
    };
    void load_dbc(const std::string& name);
    void bind_dbc_input(Bound bound, const config::Binding& b);
    std::size_t dbc_output(std::uint16_t message);
    DbcIn* dbc_input_of(const can::CanFrame& f);
    const DbcOut* dbc_output_of(const can::CanFrame& f) const;
    double capture_time_s(const can::CanFrame& f, double emulated_at_s) const;
    void deliver_canas(const Bound& b, const can::CanFrame& f);
    void deliver_dbc(DbcIn& in, const can::CanFrame& f);
    bool send_dbc(can::CanBus& bus, const Bound& b, can::CanFrame& image, double value_si,
                  PublishStatus status);
    void emulate_dbc(const Bound& in, double t_s, double value_si, const WordFault& fault);
    std::unique_ptr<can::CanBus> open_node(bool receive);  // receive false: a node that only sends
    std::unique_ptr<can::CanBus> open_transport();
    void on_readable();
    void on_readback();
    void deliver(const can::CanFrame& f);
    bool send(can::CanBus& bus, const Bound& b, double value_si, PublishStatus status, std::uint8_t node,
              std::uint8_t& message_code);
    void record(const can::CanFrame& f, FrameDirection direction);

    bool open_;
    std::string interface_;
    bool allow_loopback_ = false;
    bool loopback_ = false;
    std::uint8_t node_id_ = 1;
    int receive_buffer_bytes_ = 0;
    std::unique_ptr<can::CanBus> bus_;       // the bridge's node
    std::unique_ptr<can::CanBus> far_end_;   // the emulated sensors' node
    std::unique_ptr<can::CanBus> readback_;  // the system under test's view
    // by 11-bit id: index into inputs_ + 1 (CANaerospace), -(index into dbc_in_ + 1) (DBC), 0 unbound
    std::array<std::int32_t, 2048> input_of_id_{};
    std::optional<can::SignalMap> dbc_;
    std::string dbc_path_;
    std::vector<DbcIn> dbc_in_;
    std::vector<DbcOut> dbc_out_;
    std::vector<Bound> inputs_;
    std::vector<std::optional<std::size_t>> input_by_parameter_;
    std::vector<std::vector<Bound>> outputs_by_parameter_;
    std::array<std::uint8_t, 2048> message_code_out_{}, message_code_emulated_{};
    // An emulated node's frames carry no time: the simulation time it sampled each id at stands for one.
    std::array<double, 2048> emulated_at_s_{};
    canas::MessageCodeChecker checker_, readback_checker_;
    CanPortCounters counters_;
    PortHost* host_ = nullptr;
};

}  // namespace hilgate::engine
