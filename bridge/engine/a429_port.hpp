#pragma once
// One serial ARINC-429 converter as the bridge sees it: bytes in -> framer -> words -> bound parameters, and
// decisions -> words -> framer -> bytes out. On an emulated bus hilgate also plays the converter: the models'
// realisations are encoded onto the far end of the virtual bus, and the bridge reads them back like any other.
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/bus_port.hpp"
#include "bridge/engine/channel.hpp"
#include "drivers/arinc429/codec.hpp"
#include "drivers/arinc429/framer.hpp"
#include "drivers/serial/byte_stream.hpp"
#include "drivers/serial/reconnecting_stream.hpp"
#include "drivers/units.hpp"

namespace hilgate::engine {

struct A429Counters {
    std::uint64_t words_in = 0;
    std::uint64_t unknown_labels = 0;  // words whose label no parameter is bound to
    std::uint64_t bad_values = 0;      // bound words whose data do not decode (BCD digit above 9)
    std::uint64_t words_out = 0;
    std::uint64_t out_of_range = 0;    // values the label cannot carry (not sent, counted)
    std::uint64_t write_drops = 0;     // frames the port had no room for (nobody reading a virtual bus)
    std::uint64_t emulated_out = 0;
    std::uint64_t read_errors = 0;
};

// What a system under test reading the republished bus sees (readback = true).
struct ReadbackCounters {
    std::uint64_t words = 0;
    std::uint64_t normal = 0;  // SSM normal (or a BCD sign)
    std::uint64_t flagged = 0;  // SSM NCD / functional test / failure warning
    std::uint64_t parity_errors = 0;
    std::uint64_t framing_errors = 0;
};

class A429Port final : public BusPort, private a429::WordSink {
public:
    // With open_devices false nothing is opened (hilgate check): bindings are still resolved and checked.
    A429Port(const config::BusConfig& bus, std::uint16_t index, bool open_devices);
    ~A429Port() override;

    // Bindings name label (octal text), equipment, and sdi / channel. The intervals are the label's limits.
    Intervals bind_input(std::size_t parameter, const config::ParameterConfig& p, const config::Binding& b) override;
    void bind_output(std::size_t parameter, const config::ParameterConfig& p, const config::Binding& b) override;
    void attach(EventLoop& loop, PortHost& host) override;
    void publish(std::size_t parameter, const Decision& d, validate::Health health) override;
    // Emulation: transmit `value_si` for `parameter` as its input label, with bus faults.
    void emulate(std::size_t parameter, double t_s, double value_si, const WordFault& fault) override;
    // Emulated words written to the virtual bus and not yet decoded back (in the pty's buffers).
    std::uint64_t in_flight() const override {
        return counters_.emulated_out - std::min(counters_.emulated_out, counters_.words_in);
    }
    std::string describe() const override;  // "cobs on /tmp/hilgate/a429-in (virtual)"
    void counters(std::vector<NamedCounter>& out) const override;

    void flush() override;
    void on_readable();
    int readback_fd() const;  // -1 without readback
    void on_readback();
    const ReadbackCounters& readback() const { return readback_counters_; }
    const A429Counters& counters() const { return counters_; }
    const a429::FramerCounters& framer_counters() const { return reader_framer_->counters(); }
    // The label `parameter` is read as on this bus (null: it is not read here): its SSM table, its scaling.
    const a429::LabelDef* input_label(std::size_t parameter) const {
        return parameter < input_by_parameter_.size() && input_by_parameter_[parameter]
                   ? input_by_parameter_[parameter]->def
                   : nullptr;
    }

private:
    struct Bound {
        std::size_t parameter;
        const a429::LabelDef* def;
        units::Conversion unit;
        std::optional<unsigned> sdi;
        std::optional<unsigned> channel;
        bool circular;
    };
    void on_word(const a429::ReceivedWord& w) override;
    // A real port that was unplugged: reopen attempts from a timer; the loop forgets the old fd when it goes
    // (the framer restarts, so no word mixes both sides) and watches the new one after a reopen.
    void on_reopen_timer();
    void sync_watch();
    Bound resolve(std::size_t parameter, const config::Binding& b, bool output) const;
    // Frames bound for one stream, written once per event-loop turn; the frame ends say what a short write lost.
    struct OutBuffer {
        std::array<std::byte, 8192> bytes;
        std::array<std::uint16_t, 1024> ends;
        std::size_t size = 0, frames = 0;
    };
    bool transmit(serial::ByteStream& stream, OutBuffer& buffer, const Bound& out, double value_si, unsigned ssm,
                  bool corrupt, std::optional<double> t_s = std::nullopt);
    std::uint64_t write_out(serial::ByteStream& stream, OutBuffer& buffer);  // -> frames written
    double capture_time(const a429::ReceivedWord& w) const;
    void record(std::uint32_t word, std::uint8_t channel, FrameDirection direction, double t_s);

    a429::LabelDb db_;
    std::unique_ptr<serial::ByteStream> port_;      // the bridge's end
    serial::ReconnectingStream* reconnecting_ = nullptr;  // port_ when it is a real port (reopened when unplugged)
    EventLoop* loop_ = nullptr;
    int watched_fd_ = -1;
    std::unique_ptr<serial::ByteStream> far_end_;   // the emulated converter's end (emulated buses only)
    std::unique_ptr<a429::Framer> reader_framer_, writer_framer_;
    struct ReadbackSink;
    std::unique_ptr<serial::ByteStream> readback_;
    std::unique_ptr<a429::Framer> readback_framer_;
    std::unique_ptr<ReadbackSink> readback_sink_;
    ReadbackCounters readback_counters_;
    std::array<std::vector<Bound>, 256> inputs_by_label_;
    std::vector<std::vector<Bound>> outputs_by_parameter_;
    std::vector<std::optional<Bound>> input_by_parameter_;
    A429Counters counters_;
    std::unique_ptr<OutBuffer> out_, emulated_;  // to port_, to far_end_
    PortHost* host_ = nullptr;
    double now_s_ = 0;  // set for the duration of on_readable
};

// The SSM code whose meaning is `m` in this label's table (normal data -> "normal", or the BCD sign).
unsigned ssm_code(const a429::LabelDef& def, PublishStatus status, double value);

}  // namespace hilgate::engine
