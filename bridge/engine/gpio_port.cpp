#include "bridge/engine/gpio_port.hpp"

#include <algorithm>
#include <iostream>
#include <stdexcept>
#include <sys/epoll.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include "bridge/config/toml_reader.hpp"
#include "bridge/gpio/gpio_config.hpp"
#include "drivers/gpiod/libgpiod_v1.hpp"

namespace hilgate::engine {

using config::ConfigError;

GpioPort::GpioPort(const config::BusConfig& bus, std::uint16_t index, bool open_devices, gpio::GpioBackend* backend)
    : BusPort(bus, index), open_(open_devices), gpio_(gpio::read_gpio_config(bus.extra)), backend_(backend) {
    parameter_of_input_.resize(gpio_.inputs.size());
}

GpioPort::~GpioPort() {
    if (timer_fd_ >= 0) ::close(timer_fd_);
}

Intervals GpioPort::bind_input(std::size_t parameter, const config::ParameterConfig&, const config::Binding& b) {
    config::check_table_keys(b.spec, {"binding.gpio.source"});
    const auto input = config::get<std::string>(b.spec, "input");
    if (!input) throw ConfigError(b.file, b.line, "a source binding on a gpio bus needs input = \"<parameter of a [[bus.input]]>\"");
    for (std::size_t i = 0; i < gpio_.inputs.size(); ++i) {
        if (gpio_.inputs[i].parameter != *input) continue;
        if (parameter_of_input_[i]) throw ConfigError(b.file, b.line, "gpio input '" + *input + "' is bound twice");
        parameter_of_input_[i] = parameter;
        return {};  // a discrete changes when it changes: no expected interval
    }
    throw ConfigError(b.file, b.line, "bus '" + config().name + "' has no input '" + *input + "'");
}

void GpioPort::start() {
    if (!open_) return;
    if (!backend_) {
        own_backend_ = gpio::make_libgpiod_v1_backend();
        backend_ = own_backend_.get();
    }
    auto io = gpio::GpioIo::open(*backend_, clock_, gpio_);
    if (!io) throw ConfigError(config().file, config().line, "bus '" + config().name + "': " + io.error().message);
    io_ = std::move(*io);
}

void GpioPort::attach(EventLoop& loop, PortHost& host) {
    host_ = &host;
    if (!io_) return;
    for (const auto& source : io_->event_sources())
        loop.add(source.fd, EPOLLIN, [this, input = source.input](std::uint32_t) { io_->on_readable(input, *this); });
    // Debounce windows and pulse trains run on deadlines: a timerfd armed at the next one (flush() re-arms it
    // after every loop turn), so the loop sleeps until then instead of polling.
    const bool timed = !gpio_.pulses.empty() ||
                       std::any_of(gpio_.inputs.begin(), gpio_.inputs.end(), [](const auto& in) { return in.debounce.count() > 0; });
    if (timed) {
        timer_fd_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
        if (timer_fd_ < 0) throw std::runtime_error("bus '" + config().name + "': timerfd_create failed");
        loop.add(timer_fd_, EPOLLIN, [this](std::uint32_t) {
            std::uint64_t expirations;
            [[maybe_unused]] auto n = ::read(timer_fd_, &expirations, sizeof expirations);
            armed_.reset();
            if (const auto d = io_->next_deadline(); d && *d <= clock_.now()) io_->on_time(*this);
        });
    }
    io_->start(*this);  // each input's level as its first sample
}

void GpioPort::flush() {
    if (timer_fd_ < 0) return;
    const auto deadline = io_->next_deadline();
    if (deadline == armed_) return;
    itimerspec spec{};  // all zero: disarmed
    if (deadline) {
        const auto ns = std::max<std::int64_t>(deadline->count(), 1);  // 0 would disarm; a past time fires at once
        spec.it_value.tv_sec = ns / 1'000'000'000;
        spec.it_value.tv_nsec = ns % 1'000'000'000;
    }
    if (::timerfd_settime(timer_fd_, TFD_TIMER_ABSTIME, &spec, nullptr) == 0) armed_ = deadline;
    else ++errors_;
}

void GpioPort::on_sample(const gpio::DiscreteSample& sample) {
    for (std::size_t i = 0; i < gpio_.inputs.size(); ++i) {
        if (gpio_.inputs[i].parameter != sample.parameter || !parameter_of_input_[i]) continue;
        Measurement m;
        const auto age = clock_.now() - sample.t_capture;  // the kernel's edge time, before now
        m.t_s = std::max(0.0, host_->clock_s() - std::max(0.0, std::chrono::duration<double>(age).count()) * host_->speed());
        m.value = sample.value;
        m.quantum = 1.0;
        m.raw = static_cast<std::uint32_t>(sample.value);
        host_->on_measurement(*parameter_of_input_[i], m);
    }
}

void GpioPort::on_trigger(const gpio::TriggerEvent& trigger) {
    ++events_;
    host_->on_event(trigger.name);
}

void GpioPort::on_error(const gpio::GpioError& error) {
    if (errors_++ == 0) std::cerr << "bus '" << config().name << "': " << error.message << " (counted from now on)\n";
}

void GpioPort::on_fault(std::string_view name, std::string_view target, bool active) {
    if (!io_) return;
    io_->set_fault_active(name, active, *this);
    if (target != name) io_->set_fault_active(target, active, *this);
}

std::string GpioPort::describe() const {
    return "GPIO: " + std::to_string(gpio_.inputs.size()) + " inputs, " + std::to_string(gpio_.outputs.size()) +
           " outputs, " + std::to_string(gpio_.pulses.size()) + " pulse trains (consumer " + gpio_.consumer + ")";
}

void GpioPort::counters(std::vector<NamedCounter>& out) const {
    std::uint64_t edges = 0, samples = 0, triggers = 0, bounces = 0, missed = 0, writes = 0, write_errors = 0;
    if (io_)
        for (const auto& line : io_->status()) {
            edges += line.input.edges, samples += line.input.samples, triggers += line.input.triggers;
            bounces += line.input.rejected_bounces, missed += line.input.missed_edges;
            writes += line.output.writes + line.pulse.pulses;
            write_errors += line.output.write_errors + line.pulse.write_errors + line.input.read_errors;
        }
    out.insert(out.end(), {{"samples", samples},
                           {"writes", writes},
                           {"edges", edges},
                           {"triggers", triggers},
                           {"rejected_bounces", bounces},
                           {"missed_edges", missed},
                           {"errors", write_errors + errors_}});
}

}  // namespace hilgate::engine
