#include "bridge/stimulus/worker.hpp"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <ctime>
#include <iostream>
#include <limits>

#include "bridge/engine/event_loop.hpp"
#include "bridge/record/fixed_text.hpp"
#include "bridge/stimulus/modbus_link.hpp"
#include "drivers/net/tcp_stream.hpp"
#include "drivers/sched/placement.hpp"
#include "drivers/serial/open.hpp"

namespace hilgate::stimulus {

const char* to_string(DeviceState s) {
    switch (s) {
        case DeviceState::connecting: return "connecting";
        case DeviceState::running: return "running";
        case DeviceState::failed: return "FAILED";
        case DeviceState::safe: return "safe";
    }
    return "?";
}

std::vector<NamedCount> named_counters(const WorkerCounters& c) {
    return {{"cycles", c.cycles.load()},
            {"commands", c.commands.load()},
            {"replies", c.replies.load()},
            {"no_answer", c.no_answer.load()},
            {"garbage", c.garbage.load()},
            {"device_errors", c.device_errors.load()},
            {"mismatches", c.mismatches.load()},
            {"link_errors", c.link_errors.load()},
            {"clamped", c.clamped.load()},
            {"rate_limited", c.rate_limited.load()},
            {"reconnects", c.reconnects.load()},
            {"failures", c.failures.load()},
            {"events_dropped", c.events_dropped.load()},
            {"safe_sent", c.safe_sent.load()}};
}

namespace {

double mono_s() { return static_cast<double>(engine::monotonic_ns()) * 1e-9; }

// A Modbus device's link: the same endpoint keys, with the profile's timeout as the response timeout.
Result<std::unique_ptr<LineLink>> open_modbus(const config::StimulusConfig& c) {
    const std::chrono::milliseconds timeout(c.profile.timeout_ms);
    if (!c.host.empty()) return open_modbus_link(modbus::TcpEndpoint{c.host, c.port}, c.slave, timeout);
    auto settings = serial::parse_settings(c.baud, c.frame, "none");
    if (!settings) return tl::unexpected(Error{ErrorKind::link, c.serial + ": " + settings.error()});
    const char parity = settings->parity == serial::Parity::even ? 'E' : settings->parity == serial::Parity::odd ? 'O' : 'N';
    return open_modbus_link(modbus::SerialLine{c.serial, c.baud, parity, settings->data_bits, settings->stop_bits},
                            c.slave, timeout);
}

Result<std::unique_ptr<LineLink>> open_link(const config::StimulusConfig& c) {
    if (c.profile.transport == Transport::modbus) return open_modbus(c);
    const auto deadline = serial::Clock::now() + std::chrono::milliseconds(std::max(500, c.profile.timeout_ms * 2));
    tl::expected<std::unique_ptr<serial::ByteStream>, serial::IoError> stream;
    if (!c.host.empty()) {
        stream = net::connect_tcp(c.host, c.port, deadline);
    } else {
        auto settings = serial::parse_settings(c.baud, c.frame, "none");
        if (!settings) return tl::unexpected(Error{ErrorKind::link, c.serial + ": " + settings.error()});
        stream = serial::open_serial(c.serial, *settings);
    }
    if (!stream) return tl::unexpected(Error{ErrorKind::link, stream.error().message});
    return std::make_unique<StreamLink>(std::move(*stream), c.profile.terminator);
}

}  // namespace

StimulusWorker::StimulusWorker(const config::StimulusConfig& config, int notify_fd)
    : config_(&config),
      notify_fd_(notify_fd),
      setpoints_(config.quantities.size()),
      events_(8192),
      last_sent_(config.quantities.size(), std::numeric_limits<double>::quiet_NaN()) {
    for (auto& s : setpoints_) s.store(std::numeric_limits<double>::quiet_NaN());
    for (const auto& q : config.quantities) settle_.emplace_back(q.settle);
}

StimulusWorker::~StimulusWorker() { stop(); }

void StimulusWorker::start(double speed) {
    speed_ = speed;
    thread_ = std::thread([this] { run(); });
}

void StimulusWorker::stop() {
    {
        const std::lock_guard lock(mutex_);
        stopping_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
}

bool StimulusWorker::wait_for(double seconds) {
    std::unique_lock lock(mutex_);
    return !wake_.wait_for(lock, std::chrono::duration<double>(std::max(0.0, seconds)), [this] { return stopping_; });
}

void StimulusWorker::push(StimulusEvent e) {
    if (!events_.push(e)) counters_.events_dropped.fetch_add(1, std::memory_order_relaxed);
}

void StimulusWorker::log(TrafficKind kind, std::string_view text) {
    if (kind == TrafficKind::command) counters_.commands.fetch_add(1, std::memory_order_relaxed);
    if (kind == TrafficKind::reply) counters_.replies.fetch_add(1, std::memory_order_relaxed);
    StimulusEvent e;
    e.kind = StimulusEvent::Kind::traffic;
    e.traffic = kind;
    e.mono_ns = engine::monotonic_ns();
    record::copy_fixed(e.text, text);
    push(e);
}

void StimulusWorker::set_state(DeviceState s, std::string_view why) {
    state_.store(s, std::memory_order_relaxed);
    StimulusEvent e;
    e.kind = StimulusEvent::Kind::state;
    e.state = s;
    e.mono_ns = engine::monotonic_ns();
    record::copy_fixed(e.text, why);
    push(e);
    const std::uint64_t one = 1;
    [[maybe_unused]] auto n = ::write(notify_fd_, &one, sizeof one);
}

void StimulusWorker::count(const Error& e) {
    switch (e.kind) {
        case ErrorKind::link: counters_.link_errors.fetch_add(1); break;
        case ErrorKind::no_answer: counters_.no_answer.fetch_add(1); break;
        case ErrorKind::garbage: counters_.garbage.fetch_add(1); break;
        case ErrorKind::device_error: counters_.device_errors.fetch_add(1); break;
        case ErrorKind::mismatch: counters_.mismatches.fetch_add(1); break;
    }
}

void StimulusWorker::fail(const Error& e) {
    count(e);
    counters_.failures.fetch_add(1);
    std::cerr << "hilgate: stimulus " << config_->name << ": FAILED: " << to_string(e.kind) << ": " << e.message
              << '\n';
    set_state(DeviceState::failed, std::string(to_string(e.kind)) + ": " + e.message);
    send_safe_state();  // on the link it has, if it still carries anything
    link_.reset();
}

void StimulusWorker::send_safe_state() {
    if (!link_) {
        auto link = open_link(*config_);
        if (!link) {
            std::cerr << "hilgate: stimulus " << config_->name << ": safe state NOT sent: " << link.error().message
                      << '\n';
            return;
        }
        link_ = std::move(*link);
    }
    Session session(config_->profile, *link_, [this](TrafficKind k, std::string_view t) { log(k, t); });
    const auto safe = session.safe();
    counters_.safe_sent.fetch_add(1);
    std::string sequence;
    for (const auto& c : config_->profile.safe) sequence += (sequence.empty() ? "" : "; ") + c;
    std::cerr << "hilgate: stimulus " << config_->name << ": safe state sent (" << sequence << ")"
              << (safe ? "" : ": " + safe.error().message) << '\n';
}

bool StimulusWorker::connect_and_start() {
    auto link = open_link(*config_);
    if (!link) {
        count(link.error());
        set_state(DeviceState::connecting, link.error().message);
        return false;
    }
    link_ = std::move(*link);
    Session session(config_->profile, *link_, [this](TrafficKind k, std::string_view t) { log(k, t); });
    std::vector<double> rates(config_->profile.quantities.size(), 0.0);
    for (const auto& q : config_->quantities) rates[q.profile_index] = q.rate;
    auto started = session.start(rates);
    if (!started) {
        fail(started.error());
        return false;
    }
    std::fill(last_sent_.begin(), last_sent_.end(), std::numeric_limits<double>::quiet_NaN());
    set_state(DeviceState::running, *started);
    return true;
}

bool StimulusWorker::cycle(Session& session) {
    const double now = mono_s();
    const double dt = last_cycle_s_ > 0 ? now - last_cycle_s_ : 1.0 / config_->rate_hz;
    last_cycle_s_ = now;
    const auto& profile = config_->profile;
    std::vector<StimulusEvent> readbacks;
    readbacks.reserve(config_->quantities.size());
    for (std::size_t i = 0; i < config_->quantities.size(); ++i) {
        const auto& qc = config_->quantities[i];
        const auto& q = profile.quantities[qc.profile_index];
        const double si = setpoints_[i].load(std::memory_order_relaxed);
        if (std::isnan(si)) continue;  // no model tick yet
        double sp = q.to_si.from_si(si);
        if (sp < q.min || sp > q.max) {
            sp = std::clamp(sp, q.min, q.max);
            counters_.clamped.fetch_add(1);
        }
        if (q.max_rate > 0 && !std::isnan(last_sent_[i])) {
            // max_rate is in rate units; in device units per second through SI.
            const double rate_si = q.rate_unit.empty() ? q.max_rate * q.to_si.scale : q.max_rate * q.rate_to_si.scale;
            const double step = rate_si / q.to_si.scale * dt;
            if (std::abs(sp - last_sent_[i]) > step) {
                sp = last_sent_[i] + std::copysign(step, sp - last_sent_[i]);
                counters_.rate_limited.fetch_add(1);
            }
        }
        if (auto ok = session.command(qc.profile_index, sp, config_->verify); !ok) {
            if (ok.error().kind == ErrorKind::device_error) {
                count(ok.error());  // refused: the device is alive, the set-point did not take
            } else {
                fail(ok.error());
                return false;
            }
        }
        last_sent_[i] = sp;
        auto m = session.measure(qc.profile_index);
        if (!m) {
            fail(m.error());
            return false;
        }
        StimulusEvent e;
        e.kind = StimulusEvent::Kind::readback;
        e.quantity = static_cast<std::uint8_t>(i);
        e.mono_ns = engine::monotonic_ns();
        e.commanded = sp;
        e.value = m->value;
        e.settle = m->in_limits ? (*m->in_limits ? SettleState::settled : SettleState::moving) : SettleState::moving;
        readbacks.push_back(e);
    }
    std::uint32_t status = 0;
    const bool wants_status = std::any_of(config_->quantities.begin(), config_->quantities.end(), [&](const auto& qc) {
        return profile.quantities[qc.profile_index].settled_mask != 0;
    });
    if (wants_status && !readbacks.empty()) {
        auto s = session.status();
        if (!s) {
            fail(s.error());
            return false;
        }
        status = *s;
    }
    for (auto& e : readbacks) {
        const auto& qc = config_->quantities[e.quantity];
        const auto& q = profile.quantities[qc.profile_index];
        std::optional<bool> device_says;
        if (q.settled_mask) device_says = (status & q.settled_mask) == q.settled_mask;
        else if (q.measure_flag) device_says = e.settle == SettleState::settled;
        e.settle = settle_[e.quantity].update(now * speed_, e.commanded, e.value, device_says);
        push(e);
    }
    counters_.cycles.fetch_add(1, std::memory_order_relaxed);
    const std::uint64_t one = 1;
    [[maybe_unused]] auto n = ::write(notify_fd_, &one, sizeof one);
    return true;
}

void StimulusWorker::run() {
    sched::enter_worker_thread("hg-stimulus");
    double backoff = 0.25;
    const double period = 1.0 / config_->rate_hz;
    while (true) {
        if (!link_ && !connect_and_start()) {
            if (!wait_for(backoff)) break;
            backoff = std::min(backoff * 2, config_->reconnect_max_s);
            counters_.reconnects.fetch_add(1);
            continue;
        }
        backoff = 0.25;
        Session session(config_->profile, *link_, [this](TrafficKind k, std::string_view t) { log(k, t); });
        double next = mono_s();
        while (link_) {
            if (!cycle(session)) break;
            next += period;
            const double now = mono_s();
            if (next < now) next = now;  // fell behind: skip, never burst
            if (!wait_for(next - now)) {
                send_safe_state();
                set_state(DeviceState::safe, "the run ended");
                return;
            }
        }
        if (!wait_for(backoff)) break;
        counters_.reconnects.fetch_add(1);
    }
    send_safe_state();
    set_state(DeviceState::safe, "the run ended");
}

}  // namespace hilgate::stimulus
