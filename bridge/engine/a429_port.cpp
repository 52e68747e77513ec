#include "bridge/engine/a429_port.hpp"
#include "bridge/engine/a429_word.hpp"

#include <cmath>
#include <sys/epoll.h>

#include "bridge/config/toml_reader.hpp"
#include "bridge/record/frames.hpp"
#include "drivers/serial/open.hpp"
#include "drivers/serial/virtual_bus.hpp"

namespace hilgate::engine {

using config::ConfigError;

namespace {

serial::SerialSettings settings_of(const config::BusConfig& bus) {
    auto s = serial::parse_settings(bus.baud, bus.frame, bus.flow);
    if (!s) throw ConfigError(bus.file, bus.line, "bus '" + bus.name + "': " + s.error());
    return *s;
}

std::unique_ptr<a429::Framer> framer_of(const config::BusConfig& bus) {
    a429::FramerOptions options;
    const auto order = a429::parse_label_order(bus.label_order);
    if (!order) throw ConfigError(bus.file, bus.line, "label_order is wire or readable");
    options.label_order = *order;
    if (bus.byte_order == "little") options.byte_order = a429::ByteOrder::little;
    else if (bus.byte_order == "big") options.byte_order = a429::ByteOrder::big;
    else throw ConfigError(bus.file, bus.line, "byte_order is little or big");
    auto f = a429::make_framer(bus.framing, options);
    if (!f) throw ConfigError(bus.file, bus.line, "bus '" + bus.name + "': " + f.error());
    return std::move(*f);
}

a429::LabelDb labels_of(const config::BusConfig& bus) {
    if (bus.labels_file.empty()) return a429::LabelDb::builtin();
    auto db = a429::LabelDb::load(bus.labels_file);
    if (!db) throw ConfigError(db.error().source, db.error().line, db.error().message);
    return std::move(*db);
}

[[noreturn]] void io_failure(const config::BusConfig& bus, const serial::IoError& e) {
    throw ConfigError(bus.file, bus.line, "bus '" + bus.name + "': " + e.message);
}

}  // namespace

unsigned ssm_code(const a429::LabelDef& def, PublishStatus status, double value) {
    using a429::SsmMeaning;
    SsmMeaning want = SsmMeaning::normal;
    switch (status) {
        case PublishStatus::normal:
            want = def.encoding == a429::Encoding::bcd ? (value < 0 ? SsmMeaning::minus : SsmMeaning::plus)
                                                       : SsmMeaning::normal;
            break;
        case PublishStatus::ncd: want = SsmMeaning::no_computed_data; break;
        case PublishStatus::failure_warning: want = SsmMeaning::failure_warning; break;
        case PublishStatus::test: want = SsmMeaning::functional_test; break;
    }
    for (unsigned code = 0; code < 4; ++code)
        if (def.ssm[code] == want) return code;
    return 1;  // a table without that meaning: NCD's usual code
}

A429Port::A429Port(const config::BusConfig& bus, std::uint16_t index, bool open_devices)
    : BusPort(bus, index), db_(labels_of(bus)), reader_framer_(framer_of(bus)), writer_framer_(framer_of(bus)) {
    const auto settings = settings_of(bus);
    if (!open_devices) return;
    out_ = std::make_unique<OutBuffer>();
    if (bus.emulate) emulated_ = std::make_unique<OutBuffer>();
    if (!bus.pty.empty()) {
        auto vbus = serial::VirtualSerialBus::create(bus.pty, settings);
        if (!vbus) io_failure(bus, vbus.error());
        if (bus.emulate) {
            // The emulated converter talks on the master; the bridge opens the slave like any serial port.
            auto slave = serial::open_serial((*vbus)->slave_path(), settings, serial::Backend::termios);
            if (!slave) io_failure(bus, slave.error());
            far_end_ = std::move(*vbus);
            port_ = std::move(*slave);
        } else {
            if (bus.readback) {
                auto slave = serial::open_serial((*vbus)->slave_path(), settings, serial::Backend::termios);
                if (!slave) io_failure(bus, slave.error());
                readback_ = std::move(*slave);
                readback_framer_ = framer_of(bus);
                readback_sink_ = std::make_unique<ReadbackSink>(*this);
            }
            port_ = std::move(*vbus);
        }
    } else {
        auto port = serial::open_serial(bus.port, settings);
        if (!port) io_failure(bus, port.error());
        port_ = std::move(*port);
    }
}

struct A429Port::ReadbackSink final : a429::WordSink {
    explicit ReadbackSink(A429Port& p) : port(p) {}
    void on_word(const a429::ReceivedWord& w) override {
        auto& c = port.readback_counters_;
        ++c.words;
        if (!a429::parity_ok(w.word)) ++c.parity_errors;
        const auto* def = port.db_.view()[a429::label_of(w.word)];
        const bool normal = def && a429::ssm_valid(def->ssm[a429::ssm_of(w.word)]);
        ++(normal ? c.normal : c.flagged);
    }
    A429Port& port;
};

A429Port::~A429Port() = default;

int A429Port::readback_fd() const { return readback_ ? readback_->fd() : -1; }

void A429Port::on_readback() {
    std::array<std::byte, 4096> buffer;
    for (int i = 0; i < 16; ++i) {
        auto n = readback_->read(buffer);
        if (!n || *n == 0) break;
        readback_framer_->feed(std::span(buffer.data(), *n), *readback_sink_);
        if (*n < buffer.size()) break;  // drained: the level-triggered loop wakes again for more
    }
    readback_counters_.framing_errors = readback_framer_->counters().framing_errors;
}

std::string A429Port::describe() const {
    std::string where = config().pty.empty() ? config().port : config().pty + " (virtual)";
    return config().framing + " on " + where + (config().emulate ? ", emulated sensors" : "");
}

A429Port::Bound A429Port::resolve(std::size_t parameter, const config::Binding& b, bool output) const {
    const std::string what = output ? "a publish binding on an a429 bus" : "a source binding on an a429 bus";
    config::check_table_keys(b.spec, {"binding.a429"}, what);
    const auto label_text = config::get<std::string>(b.spec, "label");
    if (!label_text) throw ConfigError(b.file, b.line, what + " needs label = \"203\"");
    const auto label = a429::parse_label(*label_text);
    if (!label) throw ConfigError(b.file, b.line, "label '" + *label_text + "' is not three octal digits");
    const std::string equipment = config::get<std::string>(b.spec, "equipment").value_or("");
    const a429::LabelDef* def = db_.find(*label, equipment);
    if (!def)
        throw ConfigError(b.file, b.line,
                          "label " + *label_text + (equipment.empty() ? "" : " of equipment '" + equipment + "'") +
                              " is not in the label database of bus '" + config().name + "'");
    const auto unit = units::to_si(def->unit);
    if (!unit) throw ConfigError(b.file, b.line, "label " + *label_text + " has unit '" + def->unit + "' with no SI conversion");
    Bound out{parameter, def, *unit, std::nullopt, std::nullopt, false};
    if (auto sdi = config::get<std::int64_t>(b.spec, "sdi")) {
        if (*sdi < 0 || *sdi > 3 || !def->has_sdi)
            throw ConfigError(b.file, b.line, def->has_sdi ? "sdi is 0..3" : "label " + *label_text + " has no SDI");
        out.sdi = static_cast<unsigned>(*sdi);
    }
    if (auto ch = config::get<std::int64_t>(b.spec, "channel")) out.channel = static_cast<unsigned>(*ch);
    return out;
}

Intervals A429Port::bind_input(std::size_t parameter, const config::ParameterConfig&, const config::Binding& b) {
    Bound bound = resolve(parameter, b, false);
    inputs_by_label_[bound.def->label].push_back(bound);
    if (input_by_parameter_.size() <= parameter) input_by_parameter_.resize(parameter + 1);
    input_by_parameter_[parameter] = bound;
    return {bound.def->min_interval_ms / 1000.0, bound.def->max_interval_ms / 1000.0};
}

void A429Port::bind_output(std::size_t parameter, const config::ParameterConfig&, const config::Binding& b) {
    if (outputs_by_parameter_.size() <= parameter) outputs_by_parameter_.resize(parameter + 1);
    outputs_by_parameter_[parameter].push_back(resolve(parameter, b, true));
}

void A429Port::attach(EventLoop& loop, PortHost& host) {
    host_ = &host;
    if (!port_) return;
    loop.add(port_->fd(), EPOLLIN, [this](std::uint32_t) { on_readable(); });
    if (readback_) loop.add(readback_->fd(), EPOLLIN, [this](std::uint32_t) { on_readback(); });
}

void A429Port::counters(std::vector<NamedCounter>& out) const {
    const auto& c = counters_;
    const auto& f = reader_framer_->counters();
    out.insert(out.end(), {{"words_in", c.words_in},
                           {"words_out", c.words_out},
                           {"emulated_out", c.emulated_out},
                           {"framing_errors", f.framing_errors},
                           {"parity_errors", f.parity_errors},
                           {"garbage_bytes", f.garbage_bytes},
                           {"overruns", f.overruns},
                           {"unknown_labels", c.unknown_labels},
                           {"bad_values", c.bad_values},
                           {"out_of_range", c.out_of_range},
                           {"write_drops", c.write_drops},
                           {"read_errors", c.read_errors}});
    if (!readback_) return;
    const auto& r = readback_counters_;
    out.insert(out.end(), {{"readback_words", r.words},
                           {"readback_normal", r.normal},
                           {"readback_flagged", r.flagged},
                           {"readback_parity_errors", r.parity_errors},
                           {"readback_framing_errors", r.framing_errors}});
}

void A429Port::record(std::uint32_t word, std::uint8_t channel, FrameDirection direction, double t_s) {
    if (!host_ || !host_->wants_frames()) return;
    host_->on_frame(hilgate::record::frame_record_of_word(word, channel, index(), direction, t_s, realtime_ns()));
}

void A429Port::on_readable() {
    now_s_ = host_->clock_s();
    std::array<std::byte, 4096> buffer;
    for (int i = 0; i < 16; ++i) {  // bounded: other devices get their turn
        auto n = port_->read(buffer);
        if (!n) {
            ++counters_.read_errors;
            break;
        }
        if (*n == 0) break;
        reader_framer_->feed(std::span(buffer.data(), *n), *this);
        // A short read drained the port: one read(2) per wake, not a second one to hear EAGAIN (the
        // level-triggered loop wakes again for more).
        if (*n < buffer.size()) break;
    }
}

void A429Port::on_word(const a429::ReceivedWord& w) {
    ++counters_.words_in;
    record(w.word, w.channel, FrameDirection::in, capture_time(w));
    const auto& bound = inputs_by_label_[a429::label_of(w.word)];
    bool matched = false;
    for (const Bound& b : bound) {
        if (b.sdi && b.def->has_sdi && *b.sdi != a429::sdi_of(w.word)) continue;
        if (b.channel && *b.channel != w.channel) continue;
        matched = true;
        const auto value = a429::decode_value(w.word, *b.def);
        if (!value) {
            ++counters_.bad_values;
            continue;
        }
        const auto meaning = b.def->ssm[a429::ssm_of(w.word)];
        Measurement m;
        m.t_s = capture_time(w);
        m.value = b.unit.to_si(*value);
        m.quantum = b.unit.scale * b.def->resolution();
        m.status_valid = a429::ssm_valid(meaning);
        m.failure_declared = meaning == a429::SsmMeaning::failure_warning;
        m.parity_ok = a429::parity_ok(w.word);
        m.raw = w.word;
        host_->on_measurement(b.parameter, m);
    }
    if (!matched) ++counters_.unknown_labels;
}

double A429Port::capture_time(const a429::ReceivedWord& w) const {
    // An emulated converter stamps each word with the simulation time it was sampled (31 bits of us, as the
    // NAV429 recorder's clock): the latest time not after now with those low bits.
    if (!config().emulate || !w.timestamp_us) return now_s_;
    constexpr std::int64_t kWrap = std::int64_t{1} << 31;
    const auto now_us = static_cast<std::int64_t>(std::llround(now_s_ * 1e6));
    const std::int64_t back = ((now_us - static_cast<std::int64_t>(*w.timestamp_us)) % kWrap + kWrap) % kWrap;
    return static_cast<double>(now_us - back) * 1e-6;
}

std::optional<std::uint32_t> a429_word(const a429::LabelDef& def, const units::Conversion& unit, double value_si,
                                       unsigned sdi, unsigned ssm) {
    double value = unit.from_si(value_si);
    // Angles on a +-180 BNR label: republish 200 deg as -160 deg.
    if (def.unit == "deg" && def.encoding == a429::Encoding::bnr && def.range == 180)
        value -= 360.0 * std::floor((value + 180.0) / 360.0);
    auto word = a429::encode(def, value, sdi, ssm);
    if (!word) return std::nullopt;
    return *word;
}

bool A429Port::transmit(serial::ByteStream& stream, OutBuffer& buffer, const Bound& out, double value_si,
                        unsigned ssm, bool corrupt, std::optional<double> t_s) {
    auto word = a429_word(*out.def, out.unit, value_si, out.sdi.value_or(0), ssm);
    if (!word) {
        ++counters_.out_of_range;
        return false;
    }
    if (corrupt) *word ^= 0x80000000u;
    std::array<std::byte, 32> frame;
    std::optional<std::uint32_t> stamp;
    if (t_s) stamp = static_cast<std::uint32_t>(std::llround(*t_s * 1e6) & 0x7FFFFFFF);
    const a429::ReceivedWord rx{*word, static_cast<std::uint8_t>(out.channel.value_or(0)), stamp};
    const std::size_t n = writer_framer_->encode(rx, frame);
    if (buffer.size + n > buffer.bytes.size() || buffer.frames == buffer.ends.size()) {
        const bool emulated = &buffer == emulated_.get();
        (emulated ? counters_.emulated_out : counters_.words_out) += write_out(stream, buffer);
    }
    std::copy_n(frame.begin(), n, buffer.bytes.begin() + static_cast<std::ptrdiff_t>(buffer.size));
    buffer.size += n;
    buffer.ends[buffer.frames++] = static_cast<std::uint16_t>(buffer.size);
    if (&stream == port_.get() && host_ && host_->wants_frames())
        record(*word, rx.channel, FrameDirection::out, host_->clock_s());
    return true;
}

std::uint64_t A429Port::write_out(serial::ByteStream& stream, OutBuffer& buffer) {
    if (buffer.size == 0) return 0;
    const auto written = stream.write(std::span(buffer.bytes.data(), buffer.size));
    const std::size_t bytes = written ? *written : 0;
    // Frames wholly written count as sent; the rest were dropped (a partial frame is resynchronised away by
    // the reader's framer), nobody reading the virtual bus fills its buffer.
    std::size_t sent = 0;
    while (sent < buffer.frames && buffer.ends[sent] <= bytes) ++sent;
    counters_.write_drops += buffer.frames - sent;
    buffer.size = buffer.frames = 0;
    return sent;
}

void A429Port::flush() {
    if (out_ && port_) counters_.words_out += write_out(*port_, *out_);
    if (emulated_ && far_end_) counters_.emulated_out += write_out(*far_end_, *emulated_);
}

void A429Port::publish(std::size_t parameter, const Decision& d, validate::Health) {
    if (parameter >= outputs_by_parameter_.size()) return;
    for (const Bound& out : outputs_by_parameter_[parameter])
        transmit(*port_, *out_, out, d.value, ssm_code(*out.def, d.status, d.value), false);
}

void A429Port::emulate(std::size_t parameter, double t_s, double value_si, const WordFault& fault) {
    if (!far_end_ || parameter >= input_by_parameter_.size() || !input_by_parameter_[parameter] || fault.drop) return;
    const Bound& in = *input_by_parameter_[parameter];
    const unsigned ssm = fault.force_ssm.value_or(ssm_code(*in.def, PublishStatus::normal, value_si));
    transmit(*far_end_, *emulated_, in, value_si, ssm, fault.corrupt_parity, t_s);
}

}  // namespace hilgate::engine
