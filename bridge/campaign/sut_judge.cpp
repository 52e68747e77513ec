#include "bridge/campaign/sut_judge.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>

#include "bridge/engine/engine.hpp"
#include "bridge/mqtt/mqtt_publisher.hpp"

namespace hilgate::campaign {

namespace {

constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

// Watches the run: the SUT's output (its parameter's samples, or its topic's messages) against the condition
// (its edges), and the faulted parameter's first sample after the fault turned on (the fault applied on the
// bus). Called on the engine's thread.
class SutWatch final : public engine::RunObserver {
  public:
    SutWatch(engine::Engine& e, const SutSpec& sut, const RowSpec& row, std::size_t target)
        : engine_(e), sut_(sut), target_name_(row.target), target_(target), inject_s_(row.start_s) {
        if (!sut.topic.empty()) return;
        const auto& source = *e.config().parameters[sut.parameter].source;
        const config::BusConfig* bus = config::find_bus(e.config(), source.bus);
        a429_ = bus && bus->kind == config::BusKind::a429;
        raw_bit_ = a429_ ? sut.condition.bit - 1 : sut.condition.bit;
        for (const auto* port : e.a429_ports())
            if (const auto* def = port->input_label(sut.parameter)) label_ = def;
    }

    void on_sample(const engine::SampleRecord& s) override {
        if (s.silent) return;
        if (s.parameter == target_ && fault_on_s_ && !applied_s_) applied_s_ = s.t_capture_s;
        if (!sut_.topic.empty() || s.parameter != sut_.parameter) return;
        SutSample sample{s.measured, s.raw, std::nullopt};
        if (a429_ && label_) sample.ssm = label_->ssm[a429::ssm_of(s.raw)];
        observe(s.t_capture_s, sample);
    }
    // A message on the SUT's topic, posted to the engine's thread from libmosquitto's.
    void on_message(std::string_view payload) {
        if (const auto v = sut_message_value(payload)) observe(engine_.now_s(), {*v, 0, std::nullopt});
        else ++unreadable_;
    }
    void on_health(const engine::HealthEvent&) override {}
    void on_fault(std::string_view, std::string_view target, bool active, double t_s) override {
        if (active && target == target_name_ && !fault_on_s_) fault_on_s_ = t_s;
    }
    bool wants_frames() const override { return false; }

    const std::string& parameter_name() const {
        return sut_.topic.empty() ? engine_.config().parameters[sut_.parameter].name : sut_.topic;
    }
    std::uint64_t samples() const { return samples_; }
    std::uint64_t unreadable() const { return unreadable_; }
    std::optional<double> reacted_s() const { return reacted_s_; }
    std::optional<double> applied_s() const { return applied_s_; }
    const std::vector<engine::FalseAlarm>& false_alarms() const { return false_alarms_; }

  private:
    void observe(double t_s, const SutSample& sample) {
        ++samples_;
        const bool now = holds(sut_.condition, sample, raw_bit_);
        if (now && !last_) {  // a reaction: the condition turned true (or was true from the first word)
            if (t_s < inject_s_) {
                false_alarms_.push_back({parameter_name(), t_s, "the SUT's " + sut_.condition.text});
            } else if (!reacted_s_) {
                reacted_s_ = t_s;
                engine_.request_stop();
            }
        }
        last_ = now;
    }

    engine::Engine& engine_;
    const SutSpec& sut_;
    std::string target_name_;
    std::size_t target_;
    double inject_s_;
    bool a429_ = false;
    int raw_bit_ = 0;
    const a429::LabelDef* label_ = nullptr;
    bool last_ = false;
    std::uint64_t samples_ = 0, unreadable_ = 0;
    std::optional<double> reacted_s_, applied_s_, fault_on_s_;
    std::vector<engine::FalseAlarm> false_alarms_;
};

std::string seconds_text(double s) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", s);
    return text;
}

// hilgate's own view of the same fault, as evidence beside the SUT's reaction.
std::string own_detection(const engine::Summary& summary, const std::string& target) {
    for (const auto& f : summary.faults)
        if (f.fault.target == target)
            return f.detected_s ? "hilgate FAILED " + f.parameter + " at " + seconds_text(*f.detected_s) + " s (" +
                                      f.reasons + ")"
                                : "hilgate did not fail " + f.parameter;
    return "hilgate validates no parameter of " + target;
}

}  // namespace

CellResult judge_sut_cell(const CampaignConfig& c, const RowSpec& row, double magnitude, std::uint64_t seed,
                          double duration_s) {
    const auto t0 = std::chrono::steady_clock::now();
    const SutSpec& sut = *c.sut;
    CellResult r;
    r.inject_s = row.start_s;
    try {
        auto config = cell_config(c, row, magnitude, seed);
        engine::RunOptions options;
        options.live_status = false;
        options.speed = 1;  // the SUT lives in real time
        options.duration_s = std::min(duration_s, row.start_s + sut.window_s.value_or(row.for_s));
        engine::Engine e(config, options);
        std::size_t target = kNone;
        for (std::size_t i = 0; i < config.parameters.size(); ++i)
            if (config.parameters[i].model == row.target) target = i;
        SutWatch watch(e, sut, row, target);
        e.add_observer(&watch);
        // The bench publishes to its broker as `hilgate run` does (a SUT may read it there), takes no commands,
        // and reads the SUT's topic; what the connection went through is evidence, not noise on the terminal.
        std::mutex log_mutex;  // before the publisher: its threads may log until it is destroyed
        std::string broker_log;
        std::unique_ptr<mqtt::MqttPublisher> broker;
        if (config.mqtt) {
            config.mqtt->commands = false;
            mqtt::MqttPublisher::Subscription also;
            if (!sut.topic.empty())
                also = {sut.topic, [&e, &watch](std::string_view payload) {
                            e.post([&watch, text = std::string(payload)] { watch.on_message(text); });
                        }};
            broker = std::make_unique<mqtt::MqttPublisher>(
                config, [](std::string_view) { return std::string(); }, std::function<void()>{},
                [&](const std::string& line) {
                    const std::lock_guard lock(log_mutex);
                    broker_log = line;
                },
                std::move(also));
            e.add_observer(broker.get());
        }
        e.run();
        r.interrupted = e.interrupted();
        r.detected_s = watch.reacted_s();
        r.applied_s = watch.applied_s();
        r.false_alarms = watch.false_alarms();
        r.parameter = watch.parameter_name();
        r.reasons = "the SUT's " + sut.condition.text + "; " + own_detection(engine::summarise(e), row.target);
        if (watch.unreadable())
            r.reasons += "; " + std::to_string(watch.unreadable()) + " messages that were no number";
        r.end_s = e.now_s();
        r.samples = watch.samples();
        r.model_steps = e.model_steps();
        const bool judged = !r.interrupted;  // a cell Ctrl-C stopped has no verdict, rig problems included
        if (judged && !sut.topic.empty() && broker->counters().connects == 0) {
            const std::lock_guard lock(log_mutex);
            r.error = "the bench's broker " + config.mqtt->host + ":" + std::to_string(config.mqtt->port) +
                      " was not reached in " + seconds_text(r.end_s) + " s" +
                      (broker_log.empty() ? "" : " (" + broker_log + ")");
        } else if (judged && sut.topic.empty() && !watch.samples()) {
            r.error = "the SUT said nothing: no sample of '" + watch.parameter_name() + "' from bus '" +
                      config.parameters[sut.parameter].source->bus + "' in " + seconds_text(r.end_s) + " s";
        }
    } catch (const std::exception& e) {
        r.error = e.what();
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

}  // namespace hilgate::campaign
