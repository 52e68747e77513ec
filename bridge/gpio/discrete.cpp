#include "bridge/gpio/discrete.hpp"

#include <algorithm>
#include <utility>

namespace hilgate::gpio {

bool edge_matches(Edge wanted, Edge happened) {
    return wanted == Edge::both ? (happened == Edge::rising || happened == Edge::falling)
                                : wanted == happened;
}

DiscreteInput::DiscreteInput(std::string parameter, std::chrono::nanoseconds debounce,
                             std::vector<TriggerSpec> triggers, int level, Timestamp t)
    : parameter_(std::move(parameter)),
      debouncer_(debounce, level, t),
      triggers_(std::move(triggers)),
      start_(t) {}

void DiscreteInput::on_edge(const EdgeEvent& event, GpioSink& sink) {
    ++counters_.edges;
    const int raw = event.edge == Edge::rising ? 1 : 0;
    // The kernel reports both edges, so a repeat means one in between was lost (v1 has no sequence numbers).
    if (raw == debouncer_.raw_level() && event.timestamp > start_) ++counters_.missed_edges;
    const auto before = debouncer_.rejected();
    if (auto change = debouncer_.on_raw(raw, event.timestamp)) publish(*change, sink);
    counters_.rejected_bounces += debouncer_.rejected() - before;
}

void DiscreteInput::on_time(Timestamp now, GpioSink& sink) {
    if (auto change = debouncer_.on_time(now)) publish(*change, sink);
}

void DiscreteInput::publish_level(Timestamp t, GpioSink& sink) {
    sink.on_sample(DiscreteSample{parameter_, debouncer_.level(), t});
}

void DiscreteInput::publish(const LevelChange& change, GpioSink& sink) {
    ++counters_.samples;
    sink.on_sample(DiscreteSample{parameter_, change.level, change.t});
    const Edge edge = change.level > change.previous ? Edge::rising : Edge::falling;
    for (const auto& trigger : triggers_) {
        if (!edge_matches(trigger.edge, edge)) continue;
        ++counters_.triggers;
        sink.on_trigger(TriggerEvent{trigger.name, parameter_, edge, change.t});
    }
}

DiscreteOutput::DiscreteOutput(std::string name, int rest_level, std::vector<std::string> follow_faults,
                               bool any_fault)
    : name_(std::move(name)),
      rest_level_(rest_level ? 1 : 0),
      follow_faults_(std::move(follow_faults)),
      fault_active_(follow_faults_.size(), false),
      any_fault_(any_fault) {}

void DiscreteOutput::set_fault_active(std::string_view fault, bool active, std::size_t active_fault_count) {
    for (std::size_t i = 0; i < follow_faults_.size(); ++i)
        if (follow_faults_[i] == fault) fault_active_[i] = active;
    any_active_ = active_fault_count > 0;
}

void DiscreteOutput::command(int value, std::optional<std::chrono::nanoseconds> hold, Timestamp now) {
    command_ = Command{value ? 1 : 0, hold ? std::optional<Timestamp>(now + *hold) : std::nullopt};
}

void DiscreteOutput::on_time(Timestamp now) {
    if (command_ && command_->until && now >= *command_->until) command_.reset();
}

std::optional<Timestamp> DiscreteOutput::deadline() const {
    if (command_ && command_->until) return command_->until;
    return std::nullopt;
}

int DiscreteOutput::level() const {
    if (command_) return command_->value;
    const bool faulted = (any_fault_ && any_active_) ||
                         std::any_of(fault_active_.begin(), fault_active_.end(), [](bool b) { return b; });
    return faulted ? 1 - rest_level_ : rest_level_;
}

}  // namespace hilgate::gpio
