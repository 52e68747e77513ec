#include "bridge/engine/stimuli.hpp"

#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <unistd.h>
#include <ctime>
#include <stdexcept>

#include "bridge/engine/event_loop.hpp"
#include "bridge/config/config_error.hpp"

namespace hilgate::engine {

namespace {
std::size_t truth_index(const std::string& name) {
    const auto q = models::truth_quantities();
    for (std::size_t i = 0; i < q.size(); ++i)
        if (q[i].name == name) return i;
    return 0;  // parse_stimuli checked the name
}
}  // namespace

const char* to_string(StimulusRecord::Kind k) {
    switch (k) {
        case StimulusRecord::Kind::readback: return "readback";
        case StimulusRecord::Kind::state: return "state";
        case StimulusRecord::Kind::command: return "command";
        case StimulusRecord::Kind::reply: return "reply";
        case StimulusRecord::Kind::error: return "error";
    }
    return "?";
}

Stimuli::Stimuli(const config::BridgeConfig& config, bool open) : gated_(config.parameters.size(), false) {
    feeders_.resize(config.parameters.size());
    if (config.stimuli.empty()) return;
    fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (fd_ < 0) throw std::runtime_error("eventfd failed");
    for (const auto& s : config.stimuli) {
        Device d;
        d.config = &s;
        for (const auto& q : s.quantities) {
            models::BenchQuantity bq{};
            const bool settable = models::parse_bench_quantity(q.setpoint, bq);
            if (q.readback_is_truth && !settable)
                throw config::ConfigError(s.file, s.line,
                                          "stimulus '" + s.name + "': truth." + q.setpoint +
                                              " cannot come from the bench (it can: " +
                                              std::string(models::bench_quantities_text()) + "); set truth = false");
            d.truth.push_back(bq);
            d.is_truth.push_back(q.readback_is_truth);
            d.setpoint_index.push_back(truth_index(q.setpoint));
            d.quantities.emplace_back();
            for (std::size_t p : q.feeds)
                if (!config.parameters[p].validate_while_unsettled)
                    feeders_[p].emplace_back(devices_.size(), d.quantities.size() - 1);
        }
        if (open) d.worker = std::make_unique<stimulus::StimulusWorker>(s, fd_);
        devices_.push_back(std::move(d));
    }
    update_gates();
}

Stimuli::~Stimuli() {
    stop();
    if (fd_ >= 0) ::close(fd_);
}

void Stimuli::attach(EventLoop& loop, std::function<double()> clock, double speed,
                     std::function<void(const Readback&)> on_readback,
                     std::function<void(const StimulusRecord&)> on_record) {
    if (devices_.empty()) return;
    clock_ = std::move(clock);
    speed_ = speed;
    on_readback_ = std::move(on_readback);
    on_record_ = std::move(on_record);
    loop.add(fd_, EPOLLIN, [this](std::uint32_t) { on_readable(); });
    for (auto& d : devices_)
        if (d.worker) d.worker->start(speed_);
    started_ = true;
}

void Stimuli::command(const models::TruthState& commanded) {
    const auto quantities = models::truth_quantities();
    for (auto& d : devices_) {
        if (!d.worker) continue;
        for (std::size_t i = 0; i < d.setpoint_index.size(); ++i)
            d.worker->command(i, quantities[d.setpoint_index[i]].get(commanded));
    }
}

void Stimuli::on_readable() {
    std::uint64_t count;
    [[maybe_unused]] auto n = ::read(fd_, &count, sizeof count);
    const double now = clock_();
    const std::int64_t now_ns = engine::monotonic_ns();
    bool changed = false;
    for (std::size_t di = 0; di < devices_.size(); ++di) {
        auto& d = devices_[di];
        if (!d.worker) continue;
        d.worker->drain([&](const stimulus::StimulusEvent& e) {
            using Kind = stimulus::StimulusEvent::Kind;
            // Its time in run time: the age on the monotonic clock, scaled by the run's speed.
            const double t = now - static_cast<double>(now_ns - e.mono_ns) * 1e-9 * speed_;
            StimulusRecord r;
            r.t_s = t;
            r.device = d.config->name;
            r.text = e.text.data();
            if (e.kind == Kind::traffic) {
                ++traffic_;
                r.kind = e.traffic == stimulus::TrafficKind::command ? StimulusRecord::Kind::command
                         : e.traffic == stimulus::TrafficKind::reply ? StimulusRecord::Kind::reply
                                                                     : StimulusRecord::Kind::error;
                if (on_record_) on_record_(r);
                return;
            }
            if (e.kind == Kind::state) {
                d.state = e.state;
                d.why = e.text.data();
                if (e.state == stimulus::DeviceState::failed) d.last_failure = d.why;
                changed = true;
                r.kind = StimulusRecord::Kind::state;
                const std::string text = std::string(stimulus::to_string(e.state)) + ": " + d.why;
                r.text = text;
                if (on_record_) on_record_(r);
                return;
            }
            auto& q = d.quantities[e.quantity];
            const auto& pq = d.config->profile.quantities[d.config->quantities[e.quantity].profile_index];
            if (q.t_s >= 0 && q.settle != stimulus::SettleState::settled) q.unsettled_s += t - q.t_s;
            if (e.settle == stimulus::SettleState::timed_out && q.settle != stimulus::SettleState::timed_out)
                ++q.timeouts;
            changed |= e.settle != q.settle;
            q.settle = e.settle;
            q.commanded_si = pq.to_si.to_si(e.commanded);
            q.actual_si = pq.to_si.to_si(e.value);
            q.t_s = t;
            ++q.readbacks;
            if (d.is_truth[e.quantity] && on_readback_) on_readback_({di, e.quantity, d.truth[e.quantity], t, q.actual_si});
            if (on_record_) {
                r.kind = StimulusRecord::Kind::readback;
                r.quantity = pq.name;
                r.commanded = q.commanded_si;
                r.actual = q.actual_si;
                r.settle = stimulus::to_string(q.settle);
                r.text = {};
                on_record_(r);
            }
        });
    }
    if (changed) update_gates();
}

void Stimuli::update_gates() {
    for (std::size_t p = 0; p < feeders_.size(); ++p) {
        bool gate = false;
        for (const auto& [device, quantity] : feeders_[p]) {
            const auto& d = devices_[device];
            gate |= d.state != stimulus::DeviceState::running ||
                    d.quantities[quantity].settle != stimulus::SettleState::settled;
        }
        gated_[p] = gate;
    }
}

void Stimuli::stop() {
    for (auto& d : devices_)
        if (d.worker) d.worker->stop();
}

std::vector<std::string> Stimuli::faults() const {
    std::vector<std::string> out;
    for (const auto& d : devices_) {
        for (std::size_t i = 0; i < d.quantities.size(); ++i) {
            const auto& q = d.quantities[i];
            const auto& qc = d.config->quantities[i];
            const auto& name = d.config->profile.quantities[qc.profile_index].name;
            if (q.timeouts)
                out.push_back(d.config->name + "." + name + " did not settle within " +
                              std::to_string(static_cast<int>(qc.settle.max_wait_s)) + " s (" +
                              std::to_string(q.timeouts) + (q.timeouts == 1 ? " time)" : " times)"));
        }
        if (d.worker && d.worker->counters().failures.load())
            out.push_back(d.config->name + " FAILED " + std::to_string(d.worker->counters().failures.load()) +
                          " time(s), last: " + d.last_failure);
    }
    return out;
}

}  // namespace hilgate::engine
