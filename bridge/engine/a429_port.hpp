#pragma once
// One serial ARINC-429 converter as the bridge sees it: bytes in -> framer -> words -> bound parameters, and
// decisions -> words -> framer -> bytes out. On an emulated bus hilgate also plays the converter: the models'
// realisations are encoded onto the far end of the virtual bus, and the bridge reads them back like any other.
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/channel.hpp"
#include "drivers/arinc429/codec.hpp"
#include "drivers/arinc429/framer.hpp"
#include "drivers/serial/byte_stream.hpp"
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

// Bus-level faults an emulated converter applies to one parameter's words.
struct WordFault {
    std::optional<unsigned> force_ssm;  // SSM code to send instead of the normal one
    bool corrupt_parity = false;
    bool drop = false;
};

class MeasurementSink {
public:
    virtual void on_measurement(std::size_t parameter, const Measurement& m) = 0;

protected:
    ~MeasurementSink() = default;
};

class A429Port final : private a429::WordSink {
public:
    // With open_devices false nothing is opened (hilgate check): bindings are still resolved and checked.
    A429Port(const config::BusConfig& bus, bool open_devices);
    ~A429Port();

    // Bindings name label (octal text), equipment, and sdi / channel. Errors are ConfigError at the binding.
    void bind_input(std::size_t parameter, const config::Binding& b);
    void bind_output(std::size_t parameter, const config::Binding& b);
    // Interval limits of a parameter's input label, in seconds (0 when the label database gives none).
    std::pair<double, double> input_intervals(std::size_t parameter) const;

    int read_fd() const;
    void on_readable(double t_s, MeasurementSink& sink);
    int readback_fd() const;  // -1 without readback
    void on_readback();
    const ReadbackCounters& readback() const { return readback_counters_; }
    void publish(std::size_t parameter, const Decision& d);
    // Emulation: transmit `value_si` for `parameter` as its input label, with bus faults.
    void emulate(std::size_t parameter, double t_s, double value_si, const WordFault& fault);
    bool emulated() const { return bus_->emulate; }
    // Emulated words written to the virtual bus and not yet decoded back (in the pty's buffers).
    std::uint64_t in_flight() const { return counters_.emulated_out - std::min(counters_.emulated_out, counters_.words_in); }

    const config::BusConfig& config() const { return *bus_; }
    const A429Counters& counters() const { return counters_; }
    const a429::FramerCounters& framer_counters() const { return reader_framer_->counters(); }
    std::string describe() const;  // "cobs on /tmp/hilgate/a429-in (pty /dev/pts/5)"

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
    Bound resolve(std::size_t parameter, const config::Binding& b, bool output) const;
    bool transmit(serial::ByteStream& stream, const Bound& out, double value_si, unsigned ssm, bool corrupt,
                  std::optional<double> t_s = std::nullopt);
    double capture_time(const a429::ReceivedWord& w) const;

    const config::BusConfig* bus_;
    a429::LabelDb db_;
    std::unique_ptr<serial::ByteStream> port_;      // the bridge's end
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
    // set for the duration of on_readable
    MeasurementSink* sink_ = nullptr;
    double now_s_ = 0;
};

// The SSM code whose meaning is `m` in this label's table (normal data -> "normal", or the BCD sign).
unsigned ssm_code(const a429::LabelDef& def, PublishStatus status, double value);

}  // namespace hilgate::engine
