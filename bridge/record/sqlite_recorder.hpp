#pragma once
// Records a run into one SQLite file (schema in schema.hpp). The observer calls on the frame path only copy
// into preallocated bounded queues; a writer thread drains them in batched transactions (every flush interval
// or batch_rows rows). A full queue is counted and recorded. finish() (or the destructor) flushes everything;
// a crash leaves the committed batches readable (WAL).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/observer.hpp"
#include "bridge/engine/summary.hpp"
#include "bridge/record/spsc_ring.hpp"

namespace hilgate::engine {
class Engine;
}

namespace hilgate::record {

class Database;

struct RecorderOptions {
    std::size_t sample_capacity = 1 << 16;  // samples the queue holds (about 1.3 s at 50,000 samples/s)
    std::size_t event_capacity = 4096;      // health transitions and fault edges
    std::size_t frame_capacity = 1 << 16;   // raw frames (about 1.3 s at 50,000 frames/s)
    std::size_t batch_rows = 4096;          // rows per transaction at most
    int flush_interval_ms = 50;             // the writer commits at least this often while samples arrive
    // Offline producers (replay) wait for room instead of dropping; a live run never blocks the frame path.
    // A live run's writer runs at SCHED_IDLE, so its batches never delay the frame path's thread on a shared
    // core; while a queue is over half full it is back at normal priority (it must not starve into drops).
    bool wait_when_full = false;
    // What the run does when SQLite refuses a batch ([record] on_write_failure): go on (counted), or stop.
    bool stop_on_write_failure = false;
    // Called once, from the writer thread, at the first refused batch (the run stops on it when it should).
    std::function<void()> on_write_failure;
};

struct RecorderCounters {
    std::uint64_t samples_queued = 0;
    std::uint64_t samples_dropped = 0;  // the queue was full
    std::uint64_t events_dropped = 0;
    std::uint64_t samples_written = 0;
    std::uint64_t events_written = 0;
    std::uint64_t frames_queued = 0;
    std::uint64_t frames_dropped = 0;  // the frame queue was full
    std::uint64_t frames_written = 0;
    std::uint64_t batches = 0;
    std::uint64_t max_queue_fill = 0;
    std::uint64_t write_errors =
        0;  // batches SQLite refused (disk full ...): their rows are lost, and counted
    std::uint64_t writer_promotions = 0;  // times a queue passed half full and the writer left SCHED_IDLE
    // Queued, but in a batch SQLite refused: queued = written + unwritten (offered = queued + dropped).
    std::uint64_t samples_unwritten = 0, frames_unwritten = 0;
    std::uint64_t events_unwritten = 0;  // after the first refused batch nothing more is written
};

// A counter row: scope ("engine", "bus:adc-429", "parameter:mach"), name, value.
struct CounterRow {
    std::string scope;
    std::string name;
    std::uint64_t value;
};

// What the end of a run adds to the record besides the summary.
struct RunTotals {
    double end_s = 0;
    bool interrupted = false;
    std::vector<engine::FaultWindow> windows;
    std::vector<CounterRow> counters;
};
RunTotals totals_of(const engine::Engine& e);
// Every parameter's validation and substitution counters (a live run and a replay report the same set).
void add_parameter_counters(RunTotals& t, const std::vector<engine::Channel>& channels);

class SqliteRecorder final : public engine::RunObserver {
  public:
    // Creates (or truncates) `path`, writes the configuration and the parameter table, starts the writer.
    // Throws RecordError when the file cannot be written.
    static std::unique_ptr<SqliteRecorder> open(const std::string& path, const config::BridgeConfig& config,
                                                RecorderOptions options = {});
    ~SqliteRecorder() override;
    SqliteRecorder(const SqliteRecorder&) = delete;
    SqliteRecorder& operator=(const SqliteRecorder&) = delete;

    void on_sample(const engine::SampleRecord& s) override;
    void on_health(const engine::HealthEvent& e) override;
    void on_fault(std::string_view name, std::string_view target, bool active, double t_s) override;
    void on_frame(const engine::FrameRecord& f) override;
    void on_stimulus(const engine::StimulusRecord& r) override;

    // Flushes the queues, stops the writer, writes counters, fault windows and the summary. Call once, from
    // the thread that feeds the observer, after the run.
    void finish(const engine::Engine& e, const engine::Summary& summary);
    void finish(const RunTotals& totals, const engine::Summary& summary);

    // A snapshot; exact after finish().
    RecorderCounters counters() const;
    // SQLite refused a batch (disk full): the record ends at committed_until_s(), the error says why.
    bool failed() const { return write_errors_.load(std::memory_order_acquire) > 0; }
    std::string failure() const;
    double committed_until_s() const { return committed_until_s_.load(std::memory_order_relaxed); }
    // `ctl status`: "record": state recording | failed, the error, where the record ends, the counters.
    bool status(engine::ObserverStatus& out) const override;
    const std::string& path() const { return path_; }

  private:
    struct Event {
        enum class Kind : std::uint8_t { health, fault, stimulus } kind = Kind::health;
        engine::HealthEvent health{};
        bool active = false;
        double t_s = 0;
        char name[96] = {};    // fault name; stimulus: device
        char target[96] = {};  // fault target; stimulus: the command, reply, error or state text
        engine::StimulusRecord::Kind stimulus = engine::StimulusRecord::Kind::readback;
        char quantity[32] = {};
        char settle[16] = {};
        double commanded = 0, actual = 0;
    };
    SqliteRecorder(std::unique_ptr<Database> db, std::string path, std::size_t parameters,
                   RecorderOptions options);
    void writer_loop();
    std::size_t discard_unwritten();  // after a write failure: drains the queues into the unwritten counts
    template <typename T>
    bool push_or_wait(SpscRing<T>& ring, const T& v);
    void stop_writer();
    bool background() const { return !options_.wait_when_full; }
    void promote_writer();         // the frame path's side: a queue passed half full
    void demote_writer_if_idle();  // the writer's side: back to SCHED_IDLE once the queues are low
    void write_end(const RunTotals& totals, const engine::Summary& summary, bool complete);

    std::unique_ptr<Database> db_;
    std::string path_;
    RecorderOptions options_;
    std::vector<std::string> names_;  // parameter names, for the summary's tables
    SpscRing<engine::SampleRecord> samples_;
    SpscRing<Event> events_;
    SpscRing<engine::FrameRecord> frames_;
    // Producer-side counters (the frame path's thread); published to the writer through the atomics.
    std::atomic<std::uint64_t> queued_{0}, dropped_{0}, events_dropped_{0}, max_fill_{0};
    std::atomic<std::uint64_t> frames_queued_{0}, frames_dropped_{0};
    std::atomic<std::uint64_t> written_{0}, events_written_{0}, frames_written_{0}, batches_{0},
        write_errors_{0}, unwritten_{0}, frames_unwritten_{0}, events_unwritten_{0};
    std::atomic<double> committed_until_s_{0};  // the latest capture time in a committed batch
    mutable std::mutex failure_mutex_;
    std::string failure_;  // the first refused batch's error
    std::mutex wake_mutex_;
    std::condition_variable wake_;
    std::atomic<bool> kick_{false};  // a producer asks for a batch now (the waits never miss the flag)
    void kick() {
        kick_.store(true, std::memory_order_release);
        wake_.notify_one();
    }
    std::atomic<bool> stop_{false};
    std::atomic<bool> promoted_{false};
    std::atomic<std::uint64_t> promotions_{0};
    bool finished_ = false;
    std::thread writer_;
};

}  // namespace hilgate::record
