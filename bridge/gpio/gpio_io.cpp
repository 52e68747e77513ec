#include "bridge/gpio/gpio_io.hpp"

#include <algorithm>
#include <array>
#include <utility>

namespace hilgate::gpio {

struct GpioIo::Input {
    DiscreteInput logic;
    std::unique_ptr<GpioLine> line;
};

struct GpioIo::Output {
    DiscreteOutput logic;
    std::unique_ptr<GpioLine> line;
    int driven;
    OutputCounters counters;
};

struct GpioIo::Pulse {
    PulseConfig config;
    PulseTrain train;
    std::unique_ptr<GpioLine> line;
    int driven = 0;
    bool started = false;
    bool suppressed = false;
    PulseCounters counters;
};

namespace {

GpioError with_context(GpioError error, std::string_view what) {
    error.message = std::string(what) + ": " + error.message;
    return error;
}

bool contains(const std::vector<std::string>& names, std::string_view name) {
    return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

GpioIo::GpioIo(const Clock& clock) : clock_(clock) {}
GpioIo::~GpioIo() = default;

Result<std::unique_ptr<GpioIo>> GpioIo::open(GpioBackend& backend, const Clock& clock,
                                             const GpioConfig& config) {
    std::unique_ptr<GpioIo> io(new GpioIo(clock));
    if (auto opened = io->open_lines(backend, config); !opened) return tl::unexpected(opened.error());
    return io;
}

Result<GpioChip*> GpioIo::chip(GpioBackend& backend, const std::string& name) {
    for (auto& [chip_name, chip] : chips_)
        if (chip_name == name) return chip.get();
    auto opened = backend.open_chip(name);
    if (!opened) return tl::unexpected(opened.error());
    chips_.emplace_back(name, std::move(*opened));
    return chips_.back().second.get();
}

Result<void> GpioIo::open_lines(GpioBackend& backend, const GpioConfig& config) {
    // Resolves chip and line, then requests it; every error names the configured item.
    auto request = [&](const std::string& what, const LineRef& ref,
                       auto&& make) -> Result<std::unique_ptr<GpioLine>> {
        auto c = chip(backend, ref.chip);
        if (!c) return tl::unexpected(with_context(c.error(), what));
        auto offset = (*c)->find_line(ref.line);
        if (!offset) return tl::unexpected(with_context(offset.error(), what));
        auto line = make(**c, *offset);
        if (!line) return tl::unexpected(with_context(line.error(), what));
        return std::move(*line);
    };
    for (const auto& in : config.inputs) {
        const std::string what = "gpio input '" + in.parameter + "'";
        const InputSettings settings{Edge::both, in.bias, in.active_low};  // both: the level is tracked
        auto line = request(what, in.line, [&](GpioChip& c, unsigned offset) {
            return c.request_input(offset, settings, config.consumer);
        });
        if (!line) return tl::unexpected(line.error());
        auto level = (*line)->get_value();
        if (!level) return tl::unexpected(with_context(level.error(), what));
        inputs_.push_back(std::make_unique<Input>(Input{
            DiscreteInput(in.parameter, in.debounce, in.triggers, *level, clock_.now()), std::move(*line)}));
        if (const int fd = inputs_.back()->line->event_fd(); fd >= 0)
            sources_.push_back({fd, inputs_.size() - 1});
    }
    for (const auto& out : config.outputs) {
        DiscreteOutput logic(out.name, out.rest_level, out.follow_faults, out.any_fault);
        const OutputSettings settings{logic.level(), out.active_low, out.drive, Bias::as_is};
        auto line = request("gpio output '" + out.name + "'", out.line, [&](GpioChip& c, unsigned offset) {
            return c.request_output(offset, settings, config.consumer);
        });
        if (!line) return tl::unexpected(line.error());
        outputs_.push_back(
            std::make_unique<Output>(Output{std::move(logic), std::move(*line), settings.initial_value, {}}));
    }
    for (const auto& p : config.pulses) {
        const std::string what = "gpio pulse '" + p.name + "'";
        auto train = PulseTrain::make(p.rate_hz, p.width, clock_.now());
        if (!train)
            return tl::unexpected(GpioError{GpioErrc::invalid_argument, 0, what + ": " + train.error()});
        const OutputSettings settings{0, p.active_low, Drive::push_pull, Bias::as_is};
        auto line = request(what, p.line, [&](GpioChip& c, unsigned offset) {
            return c.request_output(offset, settings, config.consumer);
        });
        if (!line) return tl::unexpected(line.error());
        pulses_.push_back(std::make_unique<Pulse>(Pulse{p, *train, std::move(*line), 0, false, false, {}}));
    }
    return {};
}

void GpioIo::start(GpioSink& sink) {
    const Timestamp now = clock_.now();
    for (auto& in : inputs_) in->logic.publish_level(now, sink);
    for (auto& p : pulses_) {
        p->train = *PulseTrain::make(p->config.rate_hz, p->config.width, now);  // validated in open()
        p->started = true;
        update_pulse_suppression(*p, sink);
    }
    on_time(sink);
}

void GpioIo::on_readable(std::size_t input, GpioSink& sink) {
    if (input >= inputs_.size()) return;
    auto& in = *inputs_[input];
    std::array<EdgeEvent, 16> events{};
    for (;;) {
        auto got = in.line->read_events(events);
        if (!got) {
            ++in.logic.counters().read_errors;
            sink.on_error(with_context(got.error(), "gpio input '" + in.logic.parameter() + "'"));
            return;
        }
        for (std::size_t i = 0; i < *got; ++i) in.logic.on_edge(events[i], sink);
        if (*got < events.size()) return;
    }
}

void GpioIo::poll_inputs(GpioSink& sink) {
    for (const auto& source : sources_) on_readable(source.input, sink);
}

std::optional<Timestamp> GpioIo::next_deadline() const {
    std::optional<Timestamp> next;
    auto consider = [&next](std::optional<Timestamp> t) {
        if (t && (!next || *t < *next)) next = t;
    };
    for (const auto& in : inputs_) consider(in->logic.deadline());
    for (const auto& out : outputs_) consider(out->logic.deadline());
    for (const auto& p : pulses_)
        if (p->started && !p->suppressed) consider(p->train.next_deadline());
    return next;
}

void GpioIo::on_time(GpioSink& sink) {
    const Timestamp now = clock_.now();
    for (auto& in : inputs_) in->logic.on_time(now, sink);
    for (auto& out : outputs_) {
        out->logic.on_time(now);
        apply(*out, &sink);
    }
    for (auto& p : pulses_) {
        if (!p->started || p->suppressed || p->train.next_deadline() > now) continue;
        const int level = p->train.on_time(now);
        p->counters.pulses = p->train.pulses();
        p->counters.missed = p->train.missed();
        p->counters.max_lateness = p->train.max_lateness();
        drive_pulse(*p, level, &sink);
    }
}

void GpioIo::set_fault_active(std::string_view fault, bool active, GpioSink& sink) {
    const auto it = std::find(active_faults_.begin(), active_faults_.end(), fault);
    if (active && it == active_faults_.end()) active_faults_.emplace_back(fault);
    if (!active && it != active_faults_.end()) active_faults_.erase(it);
    for (auto& out : outputs_) {
        out->logic.set_fault_active(fault, active, active_faults_.size());
        apply(*out, &sink);
    }
    for (auto& p : pulses_) update_pulse_suppression(*p, sink);
}

void GpioIo::update_pulse_suppression(Pulse& pulse, GpioSink& sink) {
    bool suppress = false;
    for (const auto& fault : active_faults_)
        suppress = suppress || contains(pulse.config.suppress_faults, fault);
    if (suppress == pulse.suppressed) return;
    pulse.suppressed = suppress;
    if (suppress) {
        drive_pulse(pulse, 0, &sink);
    } else if (pulse.started) {
        pulse.train.resync(clock_.now());  // suppressed pulses were intended: not counted as missed
    }
}

GpioIo::Output* GpioIo::find_output(std::string_view name) {
    for (auto& out : outputs_)
        if (out->logic.name() == name) return out.get();
    return nullptr;
}

Result<void> GpioIo::command(std::string_view output, int value,
                             std::optional<std::chrono::nanoseconds> hold) {
    Output* out = find_output(output);
    if (!out)
        return tl::unexpected(
            GpioError{GpioErrc::line_not_found, 0, "no gpio output '" + std::string(output) + "'"});
    out->logic.command(value, hold, clock_.now());
    const auto errors = out->counters.write_errors;
    apply(*out, nullptr);
    if (out->counters.write_errors != errors)
        return tl::unexpected(
            GpioError{GpioErrc::io, 0, "gpio output '" + std::string(output) + "': write failed"});
    return {};
}

Result<void> GpioIo::release(std::string_view output) {
    Output* out = find_output(output);
    if (!out)
        return tl::unexpected(
            GpioError{GpioErrc::line_not_found, 0, "no gpio output '" + std::string(output) + "'"});
    out->logic.release();
    apply(*out, nullptr);
    return {};
}

void GpioIo::apply(Output& output, GpioSink* sink) {
    const int level = output.logic.level();
    if (level == output.driven) return;
    if (auto written = output.line->set_value(level); !written) {
        ++output.counters.write_errors;
        if (sink) sink->on_error(with_context(written.error(), "gpio output '" + output.logic.name() + "'"));
        return;
    }
    ++output.counters.writes;
    output.driven = level;
}

void GpioIo::drive_pulse(Pulse& pulse, int level, GpioSink* sink) {
    if (level == pulse.driven) return;
    if (auto written = pulse.line->set_value(level); !written) {
        ++pulse.counters.write_errors;
        if (sink) sink->on_error(with_context(written.error(), "gpio pulse '" + pulse.config.name + "'"));
        return;
    }
    pulse.driven = level;
}

std::optional<int> GpioIo::input_level(std::string_view parameter) const {
    for (const auto& in : inputs_)
        if (in->logic.parameter() == parameter) return in->logic.level();
    return std::nullopt;
}

std::optional<int> GpioIo::output_level(std::string_view output) const {
    for (const auto& out : outputs_)
        if (out->logic.name() == output) return out->driven;
    for (const auto& p : pulses_)
        if (p->config.name == output) return p->driven;
    return std::nullopt;
}

const InputCounters* GpioIo::input_counters(std::string_view parameter) const {
    for (const auto& in : inputs_)
        if (in->logic.parameter() == parameter) return &in->logic.counters();
    return nullptr;
}

const OutputCounters* GpioIo::output_counters(std::string_view output) const {
    for (const auto& out : outputs_)
        if (out->logic.name() == output) return &out->counters;
    return nullptr;
}

const PulseCounters* GpioIo::pulse_counters(std::string_view pulse) const {
    for (const auto& p : pulses_)
        if (p->config.name == pulse) return &p->counters;
    return nullptr;
}

std::vector<GpioLineStatus> GpioIo::status() const {
    using Kind = GpioLineStatus::Kind;
    std::vector<GpioLineStatus> rows;
    for (const auto& in : inputs_)
        rows.push_back({Kind::input, in->logic.parameter(), in->logic.level(), in->logic.counters(), {}, {}});
    for (const auto& out : outputs_)
        rows.push_back({Kind::output, out->logic.name(), out->driven, {}, out->counters, {}});
    for (const auto& p : pulses_)
        rows.push_back({Kind::pulse, p->config.name, p->driven, {}, {}, p->counters});
    return rows;
}

}  // namespace hilgate::gpio
