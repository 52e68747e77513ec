#pragma once
// GpioIo: the one object the bridge uses for GPIO discretes. It opens the configured lines through any
// GpioBackend (libgpiod v1 on the bench, FakeGpioBackend in tests), then lives in the event loop:
//
//   auto io = GpioIo::open(backend, clock, config);       // requests every line; errors name the line
//   io->start(sink);                                      // publishes each input's level, starts pulses
//   for (auto& s : io->event_sources()) epoll_add(s.fd);  // one fd per input
//   on fd readable:        io->on_readable(s.input, sink);
//   timerfd at:            io->next_deadline()  ->  io->on_time(sink);
//   fault scheduler:       io->set_fault_active("pitot_block", true, sink);
//   control / commands:    io->command("relay_adc", 0, 5s);  io->release("relay_adc");
//
// Inputs become 0/1 parameters (DiscreteSample, with the kernel's edge time) and named triggers
// (TriggerEvent); outputs follow fault states and commands; pulse outputs run drift-free trains.
// Lines are written only when their level changes; every lost edge, bounce and failed write is counted.
#include <chrono>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bridge/gpio/clock.hpp"
#include "bridge/gpio/discrete.hpp"
#include "bridge/gpio/line_spec.hpp"
#include "bridge/gpio/pulse_train.hpp"
#include "drivers/gpiod/gpio_backend.hpp"

namespace hilgate::gpio {

struct InputConfig {
    std::string parameter;  // published name, e.g. "wow"
    LineRef line;
    Bias bias = Bias::as_is;
    bool active_low = false;
    std::chrono::nanoseconds debounce{0};
    std::vector<TriggerSpec> triggers;
};

// At rest the line sits at rest_level; while a bound fault is active it takes the other level (a relay
// that is on at rest cuts the sensor's power; a lamp that is off at rest lights).
struct OutputConfig {
    std::string name;
    LineRef line;
    int rest_level = 0;
    bool active_low = false;
    Drive drive = Drive::push_pull;
    std::vector<std::string> follow_faults;
    bool any_fault = false;  // follows every fault: a "fault active" lamp
};

struct PulseConfig {
    std::string name;
    LineRef line;
    double rate_hz = 1.0;
    std::chrono::nanoseconds width{std::chrono::milliseconds(10)};
    bool active_low = false;
    std::vector<std::string> suppress_faults;  // no pulses while one is active (sync loss injection)
};

struct GpioConfig {
    std::vector<InputConfig> inputs;
    std::vector<OutputConfig> outputs;
    std::vector<PulseConfig> pulses;
    std::string consumer = "hilgate";  // shown by `hilgate gpio list` and gpioinfo
};

struct OutputCounters {
    std::uint64_t writes = 0;
    std::uint64_t write_errors = 0;
};

struct PulseCounters {
    std::uint64_t pulses = 0;
    std::uint64_t missed = 0;  // whole pulses the loop was too late to drive
    std::uint64_t write_errors = 0;
    std::chrono::nanoseconds max_lateness{0};
};

// One row of `status`: every configured line with its level and the counters of its kind.
struct GpioLineStatus {
    enum class Kind : std::uint8_t { input, output, pulse } kind;
    std::string_view name;  // parameter for inputs
    int level;              // inputs: debounced level; outputs and pulses: what the line is driven to
    InputCounters input;
    OutputCounters output;
    PulseCounters pulse;
};

class GpioIo {
  public:
    static Result<std::unique_ptr<GpioIo>> open(GpioBackend& backend, const Clock& clock,
                                                const GpioConfig& config);
    ~GpioIo();
    GpioIo(const GpioIo&) = delete;
    GpioIo& operator=(const GpioIo&) = delete;

    void start(GpioSink& sink);

    struct EventSource {
        int fd;
        std::size_t input;  // index into config.inputs
    };
    std::span<const EventSource> event_sources() const { return sources_; }
    void on_readable(std::size_t input, GpioSink& sink);
    void poll_inputs(GpioSink& sink);  // every input's pending events, for loops without epoll

    std::optional<Timestamp> next_deadline() const;
    void on_time(GpioSink& sink);  // reads the clock; call when next_deadline() has passed

    void set_fault_active(std::string_view fault, bool active, GpioSink& sink);
    // Overrides an output (for `hold`, then back to its fault schedule); error if no such output.
    Result<void> command(std::string_view output, int value,
                         std::optional<std::chrono::nanoseconds> hold = {});
    Result<void> release(std::string_view output);

    std::optional<int> input_level(std::string_view parameter) const;
    std::optional<int> output_level(std::string_view output) const;  // what the line is driven to
    const InputCounters* input_counters(std::string_view parameter) const;
    const OutputCounters* output_counters(std::string_view output) const;
    const PulseCounters* pulse_counters(std::string_view pulse) const;
    std::vector<GpioLineStatus> status() const;  // allocates: for status views, not the event path

  private:
    struct Input;
    struct Output;
    struct Pulse;
    explicit GpioIo(const Clock& clock);
    Result<void> open_lines(GpioBackend& backend, const GpioConfig& config);
    Result<GpioChip*> chip(GpioBackend& backend, const std::string& name);
    Output* find_output(std::string_view name);
    void apply(Output& output, GpioSink* sink);
    void drive_pulse(Pulse& pulse, int level, GpioSink* sink);
    void update_pulse_suppression(Pulse& pulse, GpioSink& sink);

    const Clock& clock_;
    std::vector<std::pair<std::string, std::unique_ptr<GpioChip>>> chips_;
    std::vector<std::unique_ptr<Input>> inputs_;
    std::vector<std::unique_ptr<Output>> outputs_;
    std::vector<std::unique_ptr<Pulse>> pulses_;
    std::vector<EventSource> sources_;
    std::vector<std::string> active_faults_;
};

}  // namespace hilgate::gpio
