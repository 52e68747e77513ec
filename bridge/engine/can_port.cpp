// The CAN port: its transports (SocketCAN or the loopback), the frame path in and out, emulation, counters.
#include "bridge/engine/can_port.hpp"

#include <sys/epoll.h>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>

#include "bridge/config/toml_reader.hpp"
#include "bridge/record/frames.hpp"
#include "drivers/can/loopback.hpp"
#include "drivers/socketcan/socketcan_bus.hpp"

namespace hilgate::engine {

using config::ConfigError;

namespace {

std::string describe_error(const can::CanError& e) {
    std::string out(can::to_string(e.code));
    if (e.os_errno) out += std::string(" (") + std::strerror(e.os_errno) + ")";
    return out;
}

}  // namespace

CanPort::CanPort(const config::BusConfig& bus, std::uint16_t index, bool open_devices)
    : BusPort(bus, index), open_(open_devices) {
    config::check_table_keys(bus.extra, {"bus.can"});
    interface_ = config::get<std::string>(bus.extra, "interface").value_or("");
    if (interface_.empty())
        throw ConfigError(bus.file, bus.line, "a can bus needs interface = \"can0\" (or a vcan)");
    const auto fallback = config::get<std::string>(bus.extra, "fallback").value_or("none");
    if (fallback != "none" && fallback != "loopback")
        throw ConfigError(bus.file, bus.line, "fallback is none or loopback");
    allow_loopback_ = fallback == "loopback";
    const auto node = config::get<std::int64_t>(bus.extra, "node_id").value_or(1);
    if (node < 1 || node > 255) throw ConfigError(bus.file, bus.line, "node_id is 1..255");
    node_id_ = static_cast<std::uint8_t>(node);
    receive_buffer_bytes_ =
        static_cast<int>(config::get<std::int64_t>(bus.extra, "receive_buffer_bytes").value_or(0));
    if (auto name = config::get<std::string>(bus.extra, "dbc")) load_dbc(*name);
    if (!open_devices) return;
    loopback_ = allow_loopback_ && !can::kernel_has_can();
    bus_ = open_node(true);
}

CanPort::~CanPort() = default;

// A node that only sends still gets every frame of the bus queued unless filtered: this filter passes only
// the one extended id 0x1FFFFFFF (an empty filter set means "everything" in our CanBus interface).
constexpr can::CanFilter kReceiveAlmostNothing{can::kExtendedIdMask, can::kExtendedIdMask, true};

std::unique_ptr<can::CanBus> CanPort::open_node(bool receive) {
    auto node = open_transport();
    if (!receive)
        if (auto set = node->set_filters(std::span(&kReceiveAlmostNothing, 1)); !set)
            throw ConfigError(config().file, config().line,
                              "bus '" + config().name + "': filters: " + describe_error(set.error()));
    return node;
}

std::unique_ptr<can::CanBus> CanPort::open_transport() {
    const auto& bus = config();
    if (!loopback_) {
        can::SocketCanSettings s;
        s.fd = false;  // CANaerospace is classic CAN
        s.receive_buffer_bytes = receive_buffer_bytes_;
        auto opened = can::SocketCanBus::open(interface_, s);
        if (opened) return std::move(*opened);
        if (!allow_loopback_ || bus_)
            throw ConfigError(
                bus.file, bus.line,
                "bus '" + bus.name + "': " + interface_ + ": " + describe_error(opened.error()));
        loopback_ = true;  // the interface is not there (no vcan, no permission): the in-process bus
    }
    auto opened = can::LoopbackBus::open("hilgate:" + interface_, {.queue_capacity = 4096});
    if (!opened)
        throw ConfigError(bus.file, bus.line,
                          "bus '" + bus.name + "': loopback: " + describe_error(opened.error()));
    return std::move(*opened);
}

void apply_data_type(Measurement& m, canas::DataType type, const units::Conversion& unit) {
    const bool no_value = type == canas::DataType::nodata || type == canas::DataType::error;
    m.status_valid = !no_value;
    m.failure_declared = type == canas::DataType::error;
    m.quantum = no_value || type == canas::DataType::float_ ? 0.0 : unit.scale;  // integers: one count
}

std::uint32_t no_value_raw(const canas::Message& message) {
    const std::uint32_t code =
        (std::uint32_t{message.data[1]} << 16) | (std::uint32_t{message.data[2]} << 8) | message.data[3];
    return (std::uint32_t{message.data_type} << 24) | (message.data_type == 1 ? code : 0);
}

canas::DataType no_value_type(std::uint32_t raw) {
    return (raw >> 24) == 1 ? canas::DataType::error : canas::DataType::nodata;
}

void CanPort::start() {
    if (!open_) return;
    std::vector<can::CanFilter> filters;
    for (const auto& in : inputs_)
        if (!in.dbc) filters.push_back({in.id, can::kStandardIdMask, false});
    for (const auto& in : dbc_in_)
        filters.push_back(
            {in.def->id, in.def->extended ? can::kExtendedIdMask : can::kStandardIdMask, in.def->extended});
    if (filters.empty()) filters.push_back(kReceiveAlmostNothing);  // nothing bound to read
    if (auto set = bus_->set_filters(filters); !set)
        throw ConfigError(config().file, config().line,
                          "bus '" + config().name + "': filters: " + describe_error(set.error()));
    if (emulated()) far_end_ = open_node(false);
    if (config().readback) readback_ = open_node(true);
    if (loopback_)
        std::cerr << "notice: bus '" << config().name << "': no SocketCAN interface " << interface_
                  << " here, using the in-process loopback bus\n";
}

void CanPort::attach(EventLoop& loop, PortHost& host) {
    host_ = &host;
    if (bus_) loop.add(bus_->fd(), EPOLLIN, [this](std::uint32_t) { on_readable(); });
    if (readback_) loop.add(readback_->fd(), EPOLLIN, [this](std::uint32_t) { on_readback(); });
}

void CanPort::record(const can::CanFrame& f, FrameDirection direction) {
    if (!host_ || !host_->wants_frames()) return;
    auto r = hilgate::record::frame_record_of(f, index(), direction, host_->clock_s());
    if (!r.t_capture_ns) r.t_capture_ns = realtime_ns();
    host_->on_frame(r);
}

void CanPort::on_readable() {
    can::CanFrame f;
    for (int i = 0; i < 256; ++i) {  // bounded: other devices get their turn
        auto got = bus_->receive(f);
        if (!got) {
            ++counters_.receive_errors;
            break;
        }
        if (!*got) break;
        deliver(f);
    }
}

CanPort::DbcIn* CanPort::dbc_input_of(const can::CanFrame& f) {
    if (!f.extended)
        return f.id <= 2047 && input_of_id_[f.id] < 0
                   ? &dbc_in_[static_cast<std::size_t>(-input_of_id_[f.id] - 1)]
                   : nullptr;
    for (auto& in : dbc_in_)
        if (in.def->extended && in.def->id == f.id) return &in;
    return nullptr;
}

const CanPort::DbcOut* CanPort::dbc_output_of(const can::CanFrame& f) const {
    for (const auto& out : dbc_out_)
        if (out.def->id == f.id && out.def->extended == f.extended) return &out;
    return nullptr;
}

double CanPort::capture_time_s(const can::CanFrame& f, double emulated_at_s) const {
    if (emulated())
        return emulated_at_s;  // what the emulated sensor sampled, as a converter's timestamp says
    double t_s = host_->clock_s();
    if (f.timestamp_ns) {  // the kernel's receive time, earlier than now by the queueing delay
        const double age_s = std::max(0.0, static_cast<double>(realtime_ns() - f.timestamp_ns) * 1e-9);
        t_s = std::max(0.0, t_s - age_s * host_->speed());
    }
    return t_s;
}

void CanPort::deliver(const can::CanFrame& f) {
    ++counters_.frames_in;
    record(f, FrameDirection::in);
    if (f.error || f.rtr) {
        ++counters_.unknown_ids;
        return;
    }
    if (DbcIn* in = dbc_input_of(f)) {
        deliver_dbc(*in, f);
        return;
    }
    if (f.extended || f.id > 2047 || input_of_id_[f.id] <= 0) {
        ++counters_.unknown_ids;
        return;
    }
    deliver_canas(inputs_[static_cast<std::size_t>(input_of_id_[f.id] - 1)], f);
}

void CanPort::deliver_canas(const Bound& b, const can::CanFrame& f) {
    const auto message = canas::parse(f);
    if (!message) {
        ++counters_.decode_errors;
        return;
    }
    const auto verdict = checker_.check(b.id, message->message_code);
    if (verdict == canas::MessageCodeChecker::Verdict::lost) ++counters_.lost;
    if (verdict == canas::MessageCodeChecker::Verdict::repeated) ++counters_.repeated;
    Measurement m;
    m.t_s = capture_time_s(f, emulated_at_s_[b.id]);
    m.raw = (std::uint32_t{message->data[0]} << 24) | (std::uint32_t{message->data[1]} << 16) |
            (std::uint32_t{message->data[2]} << 8) | message->data[3];
    const auto type = static_cast<canas::DataType>(message->data_type);
    if (type == canas::DataType::nodata || type == canas::DataType::error) {
        apply_data_type(m, type, b.unit);
        m.value = std::nan("");
        m.raw = no_value_raw(*message);
        host_->on_measurement(b.parameter, m);
        return;
    }
    const auto value = canas::value_of(*message);
    if (!value || value->count != 1) {
        ++counters_.decode_errors;
        return;
    }
    // The data type field describes the payload: decode by it (a node may send LONG where FLOAT was bound),
    // and count the difference, which usually means the binding or the node's configuration is wrong.
    if (value->type != b.type) ++counters_.type_mismatches;
    m.value = b.unit.to_si(value->element[0]);
    apply_data_type(m, value->type, b.unit);
    host_->on_measurement(b.parameter, m);
}

void CanPort::deliver_dbc(DbcIn& in, const can::CanFrame& f) {
    const can::MessageDef& def = *in.def;
    std::optional<std::uint64_t> selector;
    if (def.multiplexor >= 0) {
        selector = can::extract_raw(std::span(f.data.data(), f.len),
                                    def.signals[static_cast<std::size_t>(def.multiplexor)]);
        if (!selector) {
            ++counters_.decode_errors;
            return;
        }
    }
    // A frame too short for a bound signal it carries is malformed: none of it is used.
    for (std::size_t i : in.bound) {
        const can::Signal& s = def.signals[inputs_[i].dbc->signal];
        if (s.mux == can::MuxRole::multiplexed && *selector != s.mux_value) continue;
        if (can::bytes_needed(s) > f.len) {
            ++counters_.decode_errors;
            return;
        }
    }
    can::decode_message(def, f, in.values);
    Measurement m;
    m.t_s = capture_time_s(f, in.emulated_at_s);
    for (std::size_t i : in.bound) {
        const Bound& b = inputs_[i];
        const can::SignalValue& v = in.values[b.dbc->signal];
        if (!v.present) continue;  // a multiplexed signal this frame does not carry
        m.value = b.unit.to_si(v.value);
        m.raw = static_cast<std::uint32_t>(v.raw);
        m.quantum = b.dbc->quantum_si;
        host_->on_measurement(b.parameter, m);
    }
}

void CanPort::on_readback() {
    can::CanFrame f;
    for (int i = 0; i < 256; ++i) {
        auto got = readback_->receive(f);
        if (!got || !*got) break;
        if (dbc_output_of(f)) {  // a DBC signal carries no status: what went out was normal
            ++counters_.readback_frames;
            ++counters_.readback_normal;
            continue;
        }
        const auto message = canas::parse(f);
        if (!message) continue;
        ++counters_.readback_frames;
        const auto type = static_cast<canas::DataType>(message->data_type);
        ++((type == canas::DataType::nodata || type == canas::DataType::error) ? counters_.readback_flagged
                                                                               : counters_.readback_normal);
    }
}

bool CanPort::send(can::CanBus& bus, const Bound& b, double value_si, PublishStatus status, std::uint8_t node,
                   std::uint8_t& message_code) {
    tl::expected<canas::Message, canas::DecodeError> message = tl::unexpected(canas::DecodeError::bad_value);
    if (status == PublishStatus::normal) {
        const double element = b.unit.from_si(value_si);
        message = canas::make_message(b.id, node, b.type, 0, message_code, std::span(&element, 1));
        if (!message) {
            ++counters_.out_of_range;
            return false;
        }
    } else {
        const bool failed = status == PublishStatus::failure_warning;
        const double code = 0;  // ERROR carries an error code; 0: the value is not available
        message =
            canas::make_message(b.id, node, failed ? canas::DataType::error : canas::DataType::nodata, 0,
                                message_code, failed ? std::span(&code, 1) : std::span<const double>{});
        if (!message) return false;
    }
    const can::CanFrame f = canas::to_frame(*message);
    if (!bus.send(f)) {
        ++counters_.send_errors;
        return false;
    }
    ++message_code;
    if (&bus == bus_.get()) record(f, FrameDirection::out);
    return true;
}

bool CanPort::send_dbc(can::CanBus& bus, const Bound& b, can::CanFrame& image, double value_si,
                       PublishStatus status) {
    if (status != PublishStatus::normal) {
        ++counters_.withheld;
        return false;
    }
    const can::MessageDef& def = dbc_->messages[b.dbc->message];
    const can::Signal& s = def.signals[b.dbc->signal];
    if (!can::encode_signal(s, b.unit.from_si(value_si), image)) {
        ++counters_.out_of_range;
        return false;
    }
    if (s.mux == can::MuxRole::multiplexed)  // the frame carries this signal: its multiplexor says so
        can::insert_raw(std::span(image.data.data(), image.len),
                        def.signals[static_cast<std::size_t>(def.multiplexor)], s.mux_value);
    if (!bus.send(image)) {
        ++counters_.send_errors;
        return false;
    }
    if (&bus == bus_.get()) record(image, FrameDirection::out);
    return true;
}

void CanPort::publish(std::size_t parameter, const Decision& d, validate::Health) {
    if (!bus_ || parameter >= outputs_by_parameter_.size()) return;
    for (const Bound& out : outputs_by_parameter_[parameter]) {
        const bool sent = out.dbc ? send_dbc(*bus_, out, dbc_out_[out.message].image, d.value, d.status)
                                  : send(*bus_, out, d.value, d.status, node_id_, message_code_out_[out.id]);
        if (sent) ++counters_.frames_out;
    }
}

void CanPort::emulate(std::size_t parameter, double t_s, double value_si, const WordFault& fault) {
    if (!far_end_ || parameter >= input_by_parameter_.size() || !input_by_parameter_[parameter] || fault.drop)
        return;
    const Bound& in = inputs_[*input_by_parameter_[parameter]];
    if (in.dbc) return emulate_dbc(in, t_s, value_si, fault);
    // An ARINC-style SSM fault maps onto CANaerospace's types: 00 failure warning -> ERROR, 01/10 -> NODATA.
    PublishStatus status = PublishStatus::normal;
    if (fault.force_ssm && *fault.force_ssm != 3)
        status = *fault.force_ssm == 0 ? PublishStatus::failure_warning : PublishStatus::ncd;
    std::uint8_t& code = message_code_emulated_[in.id];
    emulated_at_s_[in.id] = t_s;
    if (fault.corrupt_parity) ++code;  // a frame lost on the way: the receiver sees a gap in the sequence
    if (send(*far_end_, in, value_si, status, static_cast<std::uint8_t>(node_id_ + 1), code))
        ++counters_.emulated_out;
}

// The emulated device sends a message when its lead (first non-multiplexed) signal steps, and for each step
// of a multiplexed one (one frame per multiplexor value); the other signals are written into the frame as
// they step. A status fault withholds the signal (DBC has no status); there is no parity or counter to
// corrupt.
void CanPort::emulate_dbc(const Bound& in, double t_s, double value_si, const WordFault& fault) {
    if (fault.force_ssm && *fault.force_ssm != 3) return;
    DbcIn& message = dbc_in_[in.message];
    const can::Signal& s = message.def->signals[in.dbc->signal];
    const bool sends = s.mux == can::MuxRole::multiplexed || !message.lead || &inputs_[*message.lead] == &in;
    if (!sends) {
        if (!can::encode_signal(s, in.unit.from_si(value_si), message.image)) ++counters_.out_of_range;
        return;
    }
    message.emulated_at_s = t_s;
    if (send_dbc(*far_end_, in, message.image, value_si, PublishStatus::normal)) ++counters_.emulated_out;
}

std::string CanPort::describe() const {
    std::string out = dbc_ ? "CANaerospace and DBC " + dbc_path_ + " (" +
                                 std::to_string(dbc_->messages.size()) + " messages) on "
                           : "CANaerospace on ";
    out += interface_;
    if (loopback_) out += " (in-process loopback: no SocketCAN here)";
    if (emulated()) out += ", emulated sensors";
    if (config().readback) out += ", readback";
    return out;
}

void CanPort::counters(std::vector<NamedCounter>& out) const {
    const auto& c = counters_;
    out.insert(out.end(), {{"frames_in", c.frames_in},
                           {"frames_out", c.frames_out},
                           {"emulated_out", c.emulated_out},
                           {"unknown_ids", c.unknown_ids},
                           {"decode_errors", c.decode_errors},
                           {"type_mismatches", c.type_mismatches},
                           {"lost", c.lost},
                           {"repeated", c.repeated},
                           {"out_of_range", c.out_of_range},
                           {"send_errors", c.send_errors},
                           {"receive_errors", c.receive_errors}});
    if (dbc_) out.push_back({"withheld", c.withheld});
    if (bus_) {
        const auto& k = bus_->counters();
        out.insert(out.end(), {{"kernel_rx_dropped", k.rx_dropped},
                               {"tx_enobufs_retries", k.tx_enobufs_retries},
                               {"tx_dropped", k.tx_dropped},
                               {"error_frames", k.errors.error_frames},
                               {"bus_off", k.errors.bus_off}});
    }
    if (config().readback)
        out.insert(out.end(), {{"readback_frames", c.readback_frames},
                               {"readback_normal", c.readback_normal},
                               {"readback_flagged", c.readback_flagged}});
}

}  // namespace hilgate::engine
