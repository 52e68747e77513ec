#pragma once
// A stimulus device's worker thread (hg-stimulus): at rate_hz it takes the latest set-point of each quantity
// from a lock-free mailbox, clamps it to the device's limits (value and rate), commands and verifies it, reads
// the actual value and the status, and judges whether the quantity is at its set-point. What it learns goes to
// the engine through a bounded SPSC ring and an eventfd, as the Modbus pollers do: nothing here runs on the
// frame path. A device that does not answer, answers garbage or drops the link is FAILED and reconnected with
// backoff; the safe state is sent whenever the worker stops, and after a failure before reconnecting.
#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "bridge/config/stimulus_config.hpp"
#include "bridge/record/spsc_ring.hpp"
#include "bridge/stimulus/session.hpp"

namespace hilgate::stimulus {

enum class DeviceState : std::uint8_t { connecting, running, failed, safe };
const char* to_string(DeviceState s);

// One thing the worker tells the engine. Plain data: the ring holds it by value.
struct StimulusEvent {
    enum class Kind : std::uint8_t { readback, state, traffic };
    Kind kind = Kind::readback;
    std::uint8_t quantity = 0;  // into StimulusConfig::quantities
    DeviceState state = DeviceState::connecting;
    SettleState settle = SettleState::moving;
    TrafficKind traffic = TrafficKind::command;
    std::int64_t mono_ns = 0;  // CLOCK_MONOTONIC when it happened (the readback's capture time)
    double commanded = 0;      // device units: what was sent (after clamping)
    double value = 0;          // device units: what the device measured
    std::array<char, 104> text{};  // a command, reply or error (state: why), cut to fit
};

struct WorkerCounters {
    std::atomic<std::uint64_t> cycles{0};        // set-point cycles done
    std::atomic<std::uint64_t> commands{0};      // lines sent
    std::atomic<std::uint64_t> replies{0};       // lines heard
    std::atomic<std::uint64_t> no_answer{0};     // timeouts
    std::atomic<std::uint64_t> garbage{0};       // replies that were not what was asked
    std::atomic<std::uint64_t> device_errors{0}; // commands the device refused (error queue)
    std::atomic<std::uint64_t> mismatches{0};    // set-points or rates read back wrong
    std::atomic<std::uint64_t> link_errors{0};   // connect failed, the link dropped
    std::atomic<std::uint64_t> clamped{0};       // set-points clamped to the device's limits
    std::atomic<std::uint64_t> rate_limited{0};  // set-point steps cut to the maximum rate
    std::atomic<std::uint64_t> reconnects{0};
    std::atomic<std::uint64_t> failures{0};      // times the device became FAILED
    std::atomic<std::uint64_t> events_dropped{0};  // the ring was full (the engine fell behind)
    std::atomic<std::uint64_t> safe_sent{0};     // safe-state sequences sent
};

struct NamedCount {
    std::string_view name;
    std::uint64_t value;
};
// Every counter by name, in one order (the status table, the control socket's JSON).
std::vector<NamedCount> named_counters(const WorkerCounters& c);

class StimulusWorker {
  public:
    // `notify_fd`: an eventfd the worker writes after each batch of events.
    StimulusWorker(const config::StimulusConfig& config, int notify_fd);
    ~StimulusWorker();  // stop()
    StimulusWorker(const StimulusWorker&) = delete;
    StimulusWorker& operator=(const StimulusWorker&) = delete;

    // `speed`: run seconds per wall second; the settle rule's dwell and maximum wait are in run seconds.
    void start(double speed = 1.0);
    // Ends the worker after its safe-state sequence (sent on the open link, or on a new one). Idempotent.
    void stop();
    // Engine thread: the latest set-point of quantity `q`, in SI. No lock, no syscall.
    void command(std::size_t q, double setpoint_si) {
        setpoints_[q].store(setpoint_si, std::memory_order_relaxed);
    }
    // Engine thread: what the worker said since the last call.
    template <class F>
    std::size_t drain(F&& f) {
        return events_.drain(events_.capacity(), f);
    }
    DeviceState state() const { return state_.load(std::memory_order_relaxed); }
    const WorkerCounters& counters() const { return counters_; }
    const config::StimulusConfig& config() const { return *config_; }

  private:
    void run();
    bool connect_and_start();
    bool cycle(Session& session);  // false: the device failed
    void fail(const Error& e);
    void send_safe_state();
    void count(const Error& e);
    void set_state(DeviceState s, std::string_view why);
    void push(StimulusEvent e);
    void log(TrafficKind kind, std::string_view text);
    bool wait_for(double seconds);  // false: stop was asked

    const config::StimulusConfig* config_;
    int notify_fd_;
    std::vector<std::atomic<double>> setpoints_;  // SI; NaN until the first model tick
    record::SpscRing<StimulusEvent> events_;
    std::vector<SettleTracker> settle_;
    std::vector<double> last_sent_;  // device units; NaN: nothing sent yet
    std::unique_ptr<LineLink> link_;
    std::atomic<DeviceState> state_{DeviceState::connecting};
    WorkerCounters counters_;
    std::thread thread_;
    std::mutex mutex_;
    std::condition_variable wake_;
    bool stopping_ = false;
    double last_cycle_s_ = 0;
    double speed_ = 1;
};

}  // namespace hilgate::stimulus
