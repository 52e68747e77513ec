#pragma once
// The pure logic of one discrete input and one discrete output, with no line behind them: the input turns
// kernel edges into a debounced 0/1 parameter and named triggers; the output resolves what it should drive
// from commands and fault states. GpioIo (gpio_io.hpp) joins them to requested lines.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bridge/gpio/debounce.hpp"
#include "drivers/gpiod/gpio_backend.hpp"

namespace hilgate::gpio {

// A debounced edge turned into a named event, for the fault scheduler ("start_campaign", "wow_touchdown").
struct TriggerSpec {
    std::string name;
    Edge edge = Edge::rising;  // rising / falling / both, after active-low and debounce
};

struct DiscreteSample {
    std::string_view parameter;
    int value = 0;
    Timestamp t_capture{};  // kernel edge time (or the read time for the initial level)
};

struct TriggerEvent {
    std::string_view name;
    std::string_view parameter;  // the input that fired it
    Edge edge = Edge::rising;
    Timestamp t{};
};

// Where the GPIO logic publishes; the bridge implements it.
class GpioSink {
  public:
    virtual ~GpioSink() = default;
    virtual void on_sample(const DiscreteSample& sample) = 0;
    virtual void on_trigger(const TriggerEvent& trigger) = 0;
    virtual void on_error(const GpioError& /*error*/) {}
};

struct InputCounters {
    std::uint64_t edges = 0;             // kernel events read
    std::uint64_t rejected_bounces = 0;  // raw excursions shorter than the debounce window
    std::uint64_t missed_edges = 0;      // two edges the same way: the opposite one was lost
    std::uint64_t samples = 0;           // accepted level changes published
    std::uint64_t triggers = 0;
    std::uint64_t read_errors = 0;
};

class DiscreteInput {
  public:
    DiscreteInput(std::string parameter, std::chrono::nanoseconds debounce, std::vector<TriggerSpec> triggers,
                  int level, Timestamp t);

    void on_edge(const EdgeEvent& event, GpioSink& sink);
    void on_time(Timestamp now, GpioSink& sink);
    std::optional<Timestamp> deadline() const { return debouncer_.deadline(); }
    void publish_level(Timestamp t, GpioSink& sink);  // the current level as a sample (start-up, resync)

    const std::string& parameter() const { return parameter_; }
    int level() const { return debouncer_.level(); }
    const InputCounters& counters() const { return counters_; }
    InputCounters& counters() { return counters_; }

  private:
    void publish(const LevelChange& change, GpioSink& sink);

    std::string parameter_;
    Debouncer debouncer_;
    std::vector<TriggerSpec> triggers_;
    Timestamp start_;  // edges stamped before the initial read are expected repeats, not losses
    InputCounters counters_;
};

// What an output drives: a command overrides everything (until its hold ends or it is released), then
// the fault bindings (active while one of the bound faults is active), then the rest level.
class DiscreteOutput {
  public:
    DiscreteOutput(std::string name, int rest_level, std::vector<std::string> follow_faults, bool any_fault);

    void set_fault_active(std::string_view fault, bool active, std::size_t active_fault_count);
    void command(int value, std::optional<std::chrono::nanoseconds> hold, Timestamp now);
    void release() { command_.reset(); }
    void on_time(Timestamp now);
    std::optional<Timestamp> deadline() const;  // when a held command ends

    int level() const;
    const std::string& name() const { return name_; }

  private:
    struct Command {
        int value;
        std::optional<Timestamp> until;
    };
    std::string name_;
    int rest_level_;
    std::vector<std::string> follow_faults_;
    std::vector<bool> fault_active_;  // parallel to follow_faults_
    bool any_fault_;
    bool any_active_ = false;
    std::optional<Command> command_;
};

bool edge_matches(Edge wanted, Edge happened);

}  // namespace hilgate::gpio
