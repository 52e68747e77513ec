#include "bridge/engine/engine.hpp"

#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "bridge/config/toml_reader.hpp"
#include "bridge/engine/can_port.hpp"
#include "bridge/engine/control.hpp"
#include "bridge/engine/gpio_port.hpp"
#include "bridge/engine/modbus_client_port.hpp"
#include "bridge/engine/model_setup.hpp"

namespace hilgate::engine {

using config::ConfigError;

std::pair<models::SensorModel*, std::size_t> ModelSet::find(std::string_view key) const {
    const auto dot = key.find('.');
    if (dot == std::string_view::npos) return {nullptr, 0};
    const auto sensor = key.substr(0, dot);
    const auto output = key.substr(dot + 1);
    for (const auto& s : sensors) {
        if (s.name != sensor) continue;
        const std::size_t i = s.model->output_index(output);
        if (i < s.model->outputs().size()) return {s.model.get(), i};
    }
    return {nullptr, 0};
}

std::string ModelSet::known_outputs() const {
    std::string out = "known: ";
    for (const auto& s : sensors)
        for (const auto& o : s.model->outputs()) out += s.name + "." + o.name + " ";
    if (sensors.empty()) out += "none, add [[sensor]] entries";
    return out;
}

Engine::Engine(const config::BridgeConfig& config, RunOptions options) : config_(&config), options_(options) {
    speed_ = options.speed > 0 ? options.speed : config.bench.speed;
    duration_s_ = options.duration_s >= 0 ? options.duration_s : config.bench.duration_s;
    model_dt_s_ = 1.0 / config.bench.model_rate_hz;
    auto setup = build_models(config);
    refs_ = std::make_unique<References>(std::move(setup.models), config);
    campaign_ = std::move(setup.campaign);
    campaign_->set_lookup([this](std::string_view name) -> std::optional<double> {
        const ModelSet& models = refs_->models();
        if (name.starts_with("truth.")) return models::truth_value(models.state, name.substr(6));
        auto [model, output] = models.find(name);
        if (!model) return std::nullopt;
        return model->realisation(output);
    });

    const std::size_t n = config.parameters.size();
    publishers_.resize(n);
    open_ports(options);
    channels_.reserve(n);
    // Health transitions are appended on the frame path: room for thousands, so a run's transitions do not
    // allocate there (a loaded machine makes streams go stale and recover many times).
    events_.reserve(std::max<std::size_t>(4096, 64 * n));
    for (std::size_t i = 0; i < n; ++i) {
        const auto& p = config.parameters[i];
        Intervals intervals;
        if (p.source) {
            BusPort& port = port_of(*p.source);
            intervals = port.bind_input(i, p, *p.source);
            if (intervals.wall_clock) intervals.min_s *= speed_, intervals.max_s *= speed_;
            if (port.emulated()) {
                if (!refs_->link(i).model)
                    throw ConfigError(p.file, p.line,
                                      "parameter '" + p.name + "' is on an emulated bus: it needs a model");
                const double period = intervals.emulate_every_tick ? 0.0
                                      : intervals.max_s > 0        ? 0.5 * (intervals.min_s + intervals.max_s)
                                                                   : 0.05;
                emulated_.push_back({i, &port, period, period * static_cast<double>(i % 7) / 7.0});
            }
        }
        for (const auto& b : p.publish) {
            BusPort& port = port_of(b);
            port.bind_output(i, p, b);
            publishers_[i].push_back(&port);
        }
        channels_.emplace_back(p, intervals.min_s, intervals.max_s,
                               config.bench.latency_allowance_ms * 1e-3 * speed_);
    }
    for (auto& port : ports_) port->start();
    stimuli_ = std::make_unique<Stimuli>(config, options.open_devices);
    post_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (post_fd_ < 0) throw std::runtime_error("eventfd failed");
}

void Engine::open_ports(const RunOptions& options) {
    const bool open_devices = options.open_devices;
    for (const auto& bus : config_->buses) {
        const auto index = static_cast<std::uint16_t>(ports_.size());
        switch (bus.kind) {
            case config::BusKind::a429: {
                auto port = std::make_unique<A429Port>(bus, index, open_devices);
                a429_.push_back(port.get());
                ports_.push_back(std::move(port));
                break;
            }
            case config::BusKind::modbus_server: {
                auto port = std::make_unique<ModbusServerPort>(bus, index, open_devices);
                modbus_.push_back(port.get());
                ports_.push_back(std::move(port));
                break;
            }
            case config::BusKind::can:
                ports_.push_back(std::make_unique<CanPort>(bus, index, open_devices));
                break;
            case config::BusKind::modbus_client:
                ports_.push_back(std::make_unique<ModbusClientPort>(bus, index, open_devices));
                break;
            case config::BusKind::gpio:
                ports_.push_back(std::make_unique<GpioPort>(bus, index, open_devices, options.gpio_backend));
                break;
        }
    }
}

BusPort& Engine::port_of(const config::Binding& b) const {
    for (const auto& p : ports_)
        if (p->config().name == b.bus) return *p;
    throw ConfigError(b.file, b.line, "no bus named '" + b.bus + "'");
}

Engine::~Engine() {
    stimuli_.reset();  // the safe state, also when the run ends by an exception
    control_.reset();
    if (post_fd_ >= 0) ::close(post_fd_);
}

void Engine::post(std::function<void()> f) {
    {
        const std::lock_guard lock(posted_mutex_);
        posted_.push_back(std::move(f));
    }
    const std::uint64_t one = 1;
    [[maybe_unused]] auto n = ::write(post_fd_, &one, sizeof one);
}

// Simulation time advances by whole model steps on the tick, so a process that is held up slows the
// simulation down instead of jumping it (which would make every stream look stale); between ticks it is
// interpolated from the monotonic clock for the capture times - and kept short of the next step (by 1 us),
// whose references do not exist yet: a late tick must not stamp a sample with a time replay would step to.
double Engine::clock_s() const {
    const double since_tick = static_cast<double>(monotonic_ns() - tick_ns_) * 1e-9 * speed_;
    return now_s_ + std::clamp(since_tick, 0.0, model_dt_s_ - 1e-6);
}

void Engine::on_measurement(std::size_t parameter, const Measurement& m) {
    ReferenceValue ref = refs_->at(parameter, m.t_s);
    ref.paused = stimuli_->gated(parameter);
    const Decision d = channels_[parameter].on_measurement(m, ref, events_, parameter);
    refs_->observe(parameter, m, channels_[parameter]);
    publish(parameter, d);
    if (observers_.empty()) return;
    const SampleRecord r = measured_sample(channels_[parameter], parameter, m, now_s_, realtime_ns(), d);
    for (auto* o : observers_) o->on_sample(r);
    report_events();
}

void Engine::report_events() {
    for (; events_reported_ < events_.size(); ++events_reported_)
        for (auto* o : observers_) o->on_health(events_[events_reported_]);
}

void Engine::on_event(std::string_view name) {
    campaign_->notify_event(name, clock_s());
}

void Engine::on_frame(const FrameRecord& f) {
    for (auto* o : observers_) o->on_frame(f);
}

void Engine::refresh_fault_windows() {
    if (campaign_->revision() == windows_revision_) return;  // off the tick path: only when the campaign changed
    windows_ = campaign_->windows();
    windows_revision_ = campaign_->revision();
    fault_active_.resize(windows_.size(), false);
}

void Engine::report_faults() {
    refresh_fault_windows();
    const auto& windows = windows_;
    for (std::size_t i = 0; i < windows.size(); ++i) {
        const bool active = now_s_ >= windows[i].start_s && now_s_ < windows[i].end_s;
        if (active == fault_active_[i]) continue;
        fault_active_[i] = active;
        for (auto* o : observers_) o->on_fault(windows[i].name, windows[i].target, active, now_s_);
        for (auto& port : ports_) port->on_fault(windows[i].name, windows[i].target, active);
    }
}

void Engine::publish(std::size_t parameter, const Decision& d) {
    const auto health = channels_[parameter].validator().health();
    for (BusPort* port : publishers_[parameter]) port->publish(parameter, d, health);
}

bool Engine::emulated_words_in_flight() const {
    for (const auto& port : ports_)
        if (port->emulated() && port->in_flight() > 0) return true;
    return false;
}

void Engine::emulate_sensors() {
    for (auto& e : emulated_) {
        if (e.next_s > now_s_) continue;
        e.next_s += e.period_s;
        if (e.next_s < now_s_) e.next_s = now_s_ + e.period_s;  // fell behind: skip, never burst
        const auto& key = config_->parameters[e.parameter].model;
        const ModelLink& link = refs_->link(e.parameter);
        if (!link.model->available(link.output)) continue;
        const auto value = campaign_->apply(key, now_s_, link.model->realisation(link.output));
        if (!value) continue;  // dropout
        e.port->emulate(e.parameter, now_s_, *value, campaign_->word_fault(key, now_s_));
    }
}

void Engine::model_tick(std::uint64_t expirations) {
    if (expirations > 1) late_ticks_ += expirations - 1;
    // Simulated time waits for the emulated words still in the ptys (a kernel worker moves them, and it can
    // lag on a loaded machine): otherwise their streams would look stale. Bounded: after 200 ms it goes on.
    if (emulated_words_in_flight() && monotonic_ns() - tick_ns_ < 200'000'000) {
        ++held_ticks_;
        return;
    }
    // Real time (speed 1) catches up on missed ticks; faster-than-real-time simulation slips instead.
    const std::uint64_t steps = speed_ == 1.0 ? std::min<std::uint64_t>(expirations, 100) : 1;
    for (std::uint64_t i = 0; i < steps; ++i) refs_->step(refs_->t_s() + model_dt_s_);
    now_s_ = refs_->t_s();
    tick_ns_ = monotonic_ns();
    stimuli_->command(refs_->commanded());
    emulate_sensors();
    for (std::size_t i = 0; i < channels_.size(); ++i) {
        const auto d = channels_[i].on_tick(now_s_, refs_->at(i, now_s_), events_, i);
        if (!d) continue;
        publish(i, *d);
        if (observers_.empty()) continue;
        const SampleRecord r = silent_sample(channels_[i], i, now_s_, realtime_ns(), *d);
        for (auto* o : observers_) o->on_sample(r);
    }
    report_faults();  // observers and GPIO outputs follow the fault edges
    if (!observers_.empty()) report_events();
    if (duration_s_ > 0 && now_s_ >= duration_s_) loop_.stop();
}

void Engine::run() {
    loop_.stop_on_signals();
    for (auto& port : ports_) port->attach(loop_, *this);
    loop_.after_dispatch([this] {
        for (auto& port : ports_) port->flush();
    });
    loop_.add(post_fd_, EPOLLIN, [this](std::uint32_t) {
        std::uint64_t count;
        [[maybe_unused]] auto n = ::read(post_fd_, &count, sizeof count);
        std::vector<std::function<void()>> work;
        {
            const std::lock_guard lock(posted_mutex_);
            work.swap(posted_);
        }
        for (auto& f : work) f();
    });
    if (!config_->bench.control_socket.empty())
        control_ = std::make_unique<ControlServer>(config_->bench.control_socket, *this, loop_);
    tick_ns_ = monotonic_ns();  // the references stand at t = 0 since construction
    const auto tick_ns = static_cast<std::int64_t>(model_dt_s_ / speed_ * 1e9);
    loop_.every(std::max<std::int64_t>(tick_ns, 100'000), [this](std::uint64_t n) { model_tick(n); });
    if (status_printer_) {
        const auto status_ns = static_cast<std::int64_t>(1e9 / config_->bench.status_rate_hz);
        loop_.every(status_ns, [this](std::uint64_t) { status_printer_(); });
    }
    refresh_fault_windows();  // before the first tick, which may come after the first frames
    stimuli_->command(refs_->commanded());  // the first set-points: where the profile starts
    stimuli_->attach(
        loop_, [this] { return clock_s(); }, speed_,
        [this](const Stimuli::Readback& r) { refs_->set_bench_value(r.truth, r.t_s, r.value_si); },
        [this](const StimulusRecord& r) {
            for (auto* o : observers_) o->on_stimulus(r);
        });
    loop_.run();
    stimuli_->stop();  // safe state first: the bench is left safe before anything else is torn down
    for (auto& port : ports_) port->stop();  // pollers stop: the final table, record and report agree
}

Summary summarise(const Engine& e) {
    return summarise(e.campaign().windows(), e.events(), e.config().parameters, e.now_s());
}

}  // namespace hilgate::engine
