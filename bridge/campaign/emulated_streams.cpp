#include "bridge/campaign/emulated_streams.hpp"

#include <cmath>

#include "bridge/config/toml_reader.hpp"
#include "bridge/engine/a429_port.hpp"
#include "bridge/engine/a429_word.hpp"
#include "bridge/engine/can_port.hpp"
#include "drivers/arinc429/codec.hpp"
#include "drivers/can/canaerospace.hpp"

namespace hilgate::campaign {

namespace {

// The engine's choice for an emulated entry (Engine's constructor): every tick when polled, else half-way
// between the stream's min and max interval, else 20 Hz.
double emulate_period(const replay::StreamEncoding& e) {
    if (e.poll_s > 0) return 0.0;
    return e.max_interval_s > 0 ? 0.5 * (e.min_interval_s + e.max_interval_s) : 0.05;
}

std::optional<replay::RecordedSample> a429_sample(const replay::StreamEncoding& e, const EmulatedStream& s,
                                                  double value_si, const engine::WordFault& fault) {
    const unsigned ssm =
        fault.force_ssm.value_or(engine::ssm_code(*e.label, engine::PublishStatus::normal, value_si));
    auto word = engine::a429_word(*e.label, s.unit, value_si, s.sdi, ssm);
    if (!word) return std::nullopt;
    if (fault.corrupt_parity) *word ^= 0x80000000u;
    replay::RecordedSample r{};
    const auto decoded = a429::decode_value(*word, *e.label);
    r.measured = decoded ? s.unit.to_si(*decoded) : std::nan("");
    r.raw = *word;
    return r;
}

// CANaerospace: the message the emulated node sends, read back as the port reads it.
std::optional<replay::RecordedSample> can_sample(const engine::CanBinding& b, const EmulatedStream& s,
                                                 double value_si, const engine::WordFault& fault) {
    replay::RecordedSample r{};
    if (fault.force_ssm && *fault.force_ssm != 3) {
        const bool failed = *fault.force_ssm == 0;
        const double code = 0;
        auto m = canas::make_message(s.can_id, 1, failed ? canas::DataType::error : canas::DataType::nodata,
                                     0, 0, failed ? std::span(&code, 1) : std::span<const double>{});
        if (!m) return std::nullopt;
        r.measured = std::nan("");
        r.raw = engine::no_value_raw(*m);
        return r;
    }
    const double element = b.unit.from_si(value_si);
    auto m = canas::make_message(s.can_id, 1, b.type, 0, 0, std::span(&element, 1));
    if (!m) return std::nullopt;
    const auto v = canas::value_of(*m);
    if (!v || v->count != 1) return std::nullopt;
    r.measured = b.unit.to_si(v->element[0]);
    r.raw = (std::uint32_t{m->data[0]} << 24) | (std::uint32_t{m->data[1]} << 16) |
            (std::uint32_t{m->data[2]} << 8) | m->data[3];
    return r;
}

}  // namespace

EmulatedStreams::EmulatedStreams(const config::BridgeConfig& config, const replay::RecordedStreams& encodings)
    : encodings_(&encodings) {
    for (std::size_t i = 0; i < config.parameters.size(); ++i) {
        const auto& p = config.parameters[i];
        if (!p.source) continue;
        const auto* bus = config::find_bus(config, p.source->bus);
        if (!bus || !bus->emulate)
            throw config::ConfigError(p.source->file, p.source->line,
                                      "parameter '" + p.name + "' is on bus '" + p.source->bus +
                                          "', which is not emulated: an in-process cell cannot play it");
        const auto& e = encodings.encoding(i);
        EmulatedStream s;
        s.parameter = i;
        s.emulate_period_s = emulate_period(e);
        s.deliver_period_s = e.poll_s > 0 ? e.poll_s : s.emulate_period_s;
        s.next_emulate_s = s.emulate_period_s * static_cast<double>(i % 7) / 7.0;
        s.next_deliver_s = s.deliver_period_s * static_cast<double>(i % 7) / 7.0;
        if (e.label) {
            s.unit = *units::to_si(e.label->unit);
            s.sdi = static_cast<unsigned>(config::get<std::int64_t>(p.source->spec, "sdi").value_or(0));
        }
        if (e.can) s.can_id = e.can->id;
        streams_.push_back(s);
    }
}

std::optional<replay::RecordedSample> EmulatedStreams::sample(const EmulatedStream& s, double t_s,
                                                              double value_si,
                                                              const engine::WordFault& fault) const {
    if (fault.drop) return std::nullopt;
    const auto& e = encodings_->encoding(s.parameter);
    std::optional<replay::RecordedSample> r;
    if (e.label) {
        r = a429_sample(e, s, value_si, fault);
    } else if (e.can) {
        if (fault.corrupt_parity) return std::nullopt;  // a frame lost on the way
        r = can_sample(*e.can, s, value_si, fault);
    } else {
        r = replay::RecordedSample{};
        // A register of counts holds whole counts; a float register holds a float.
        r->measured = e.quantum_si > 0 ? std::round(value_si / e.quantum_si) * e.quantum_si
                                       : static_cast<double>(static_cast<float>(value_si));
    }
    if (!r) return r;
    r->parameter = static_cast<std::uint32_t>(s.parameter);
    r->t_capture_s = t_s;
    r->t_decided_s = t_s;
    return r;
}

}  // namespace hilgate::campaign
