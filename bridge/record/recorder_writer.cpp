// The recorder's writer thread (batched transactions off the frame path) and the end-of-run tables.
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>

#include "bridge/engine/engine.hpp"
#include "bridge/record/frame_block.hpp"
#include "bridge/record/sqlite_db.hpp"
#include "bridge/record/sqlite_recorder.hpp"
#include "drivers/sched/placement.hpp"

namespace hilgate::record {

namespace {

constexpr int kSampleColumns = 16;
// Samples go 32 to one multi-row INSERT: one statement step per 32 rows (with the packed frames and SQLite's
// mutexes off, the writer's CPU per row fell from 0.85 to 0.36 us in bench_record).
constexpr std::size_t kSamplesPerInsert = 32;

std::string sample_insert_sql(std::size_t rows) {
    std::string row = "(?";
    for (int c = 1; c < kSampleColumns; ++c) row += ", ?";
    row += ")";
    std::string sql = "INSERT INTO samples VALUES" + row;
    for (std::size_t r = 1; r < rows; ++r) sql += ", " + row;
    return sql;
}

// Binds a sample as row `row` of a multi-row INSERT.
void bind_sample(Statement& q, const engine::SampleRecord& s, std::size_t row) {
    const int b = static_cast<int>(row) * kSampleColumns;
    q.bind(b + 1, static_cast<std::int64_t>(s.parameter))
        .bind(b + 2, s.t_capture_s)
        .bind(b + 3, s.t_publish_ns);
    q.bind(b + 4, static_cast<std::int64_t>(s.raw)).bind(b + 5, s.measured).bind(b + 6, s.expected);
    // SQLite stores an infinite sigma (no reference) as Inf, which readers get back as such.
    q.bind(b + 7, s.sigma).bind(b + 8, s.residual).bind(b + 9, s.ratio);
    q.bind(b + 10, static_cast<std::int64_t>(s.health)).bind(b + 11, static_cast<std::int64_t>(s.reasons));
    q.bind(b + 12, s.decision.value).bind(b + 13, static_cast<std::int64_t>(s.decision.status));
    q.bind(b + 14, static_cast<std::int64_t>(s.decision.substituted ? (s.decision.fused ? 2 : 1) : 0));
    q.bind(b + 15, static_cast<std::int64_t>(s.silent)).bind(b + 16, s.t_decided_s);
}

// Samples in groups of kSamplesPerInsert through one statement, the rest one by one.
class SampleInserts {
  public:
    explicit SampleInserts(Database& db)
        : many_(db.prepare(sample_insert_sql(kSamplesPerInsert))), one_(db.prepare(sample_insert_sql(1))) {}
    void add(const engine::SampleRecord& s) {
        pending_[n_++] = s;
        if (n_ < kSamplesPerInsert) return;
        for (std::size_t i = 0; i < n_; ++i) bind_sample(many_, pending_[i], i);
        many_.exec();
        n_ = 0;
    }
    void flush() {
        for (std::size_t i = 0; i < n_; ++i) {
            bind_sample(one_, pending_[i], 0);
            one_.exec();
        }
        n_ = 0;
    }
    void discard() { n_ = 0; }

  private:
    Statement many_, one_;
    std::array<engine::SampleRecord, kSamplesPerInsert> pending_{};
    std::size_t n_ = 0;
};

// A batch's frames as one frame_blocks row (frame_block.hpp).
class FrameBlocks {
  public:
    FrameBlocks(Database& db, std::size_t batch_rows)
        : insert_(db.prepare("INSERT INTO frame_blocks VALUES(?, ?, ?, ?)")) {
        block_.reserve(batch_rows * kMaxFrameBytes);
    }
    void add(const engine::FrameRecord& f) {
        if (count_++ == 0) first_t_s_ = f.t_capture_s;
        last_t_s_ = f.t_capture_s;
        append_frame(block_, f);
    }
    void flush() {
        if (count_ == 0) return;
        insert_.bind(1, first_t_s_).bind(2, last_t_s_).bind(3, static_cast<std::int64_t>(count_));
        insert_.bind_blob(4, block_).exec();
        discard();
    }
    void discard() {
        block_.clear();
        count_ = 0;
    }

  private:
    Statement insert_;
    std::vector<std::uint8_t> block_;
    std::size_t count_ = 0;
    double first_t_s_ = 0, last_t_s_ = 0;
};

struct Inserts {
    SampleInserts samples;
    FrameBlocks frames;
    Statement health, fault, stimulus;
    Inserts(Database& db, std::size_t batch_rows)
        : samples(db),
          frames(db, batch_rows),
          health(db.prepare("INSERT INTO health VALUES(?, ?, ?, ?, ?)")),
          fault(db.prepare("INSERT INTO faults VALUES(?, ?, ?, ?)")),
          stimulus(db.prepare("INSERT INTO stimulus VALUES(?, ?, ?, ?, ?, ?, ?, ?)")) {}
};

}  // namespace

void SqliteRecorder::demote_writer_if_idle() {
    if (!promoted_.load(std::memory_order_acquire) || stop_.load(std::memory_order_acquire)) return;
    if (samples_.size() > samples_.capacity() / 4 || frames_.size() > frames_.capacity() / 4) return;
    sched::set_policy(pthread_self(), SCHED_IDLE);
    promoted_.store(false, std::memory_order_release);  // a producer that promoted meanwhile will again
}

std::size_t SqliteRecorder::discard_unwritten() {
    const std::size_t n = samples_.drain(options_.batch_rows, [](const engine::SampleRecord&) {});
    const std::size_t frames = frames_.drain(options_.batch_rows, [](const engine::FrameRecord&) {});
    const std::size_t events = events_.drain(options_.batch_rows, [](const Event&) {});
    unwritten_.fetch_add(n, std::memory_order_relaxed);
    frames_unwritten_.fetch_add(frames, std::memory_order_relaxed);
    events_unwritten_.fetch_add(events, std::memory_order_relaxed);
    return std::max({n, frames, events});
}

void SqliteRecorder::writer_loop() {
    if (background()) sched::set_policy(pthread_self(), SCHED_IDLE);  // unprivileged: lowering is always allowed
    Inserts q(*db_, options_.batch_rows);
    const auto interval = std::chrono::milliseconds(options_.flush_interval_ms);
    for (;;) {
        const bool stopping = stop_.load(std::memory_order_acquire);
        std::size_t rows = 0, n = 0, frames = 0;
        // The record ended at the first refused batch: a later one that happens to fit would leave a hole and a
        // record that goes on past where the run said it ends. The rest is counted, not written.
        const bool ended = write_errors_.load(std::memory_order_acquire) > 0;
        if (ended) rows = discard_unwritten();
        if (!ended) {
            try {
                db_->exec("BEGIN");
                double until_s = committed_until_s_.load(std::memory_order_relaxed);
                n = samples_.drain(options_.batch_rows, [&](const engine::SampleRecord& s) {
                    q.samples.add(s);
                    until_s = std::max(until_s, s.t_capture_s);
                });
                q.samples.flush();
                frames = frames_.drain(options_.batch_rows, [&](const engine::FrameRecord& f) { q.frames.add(f); });
                q.frames.flush();
                rows = std::max(n, frames);
                rows = std::max(rows, events_.drain(options_.batch_rows, [&](const Event& e) {
                    if (e.kind == Event::Kind::fault) {
                        q.fault.bind(1, std::string_view(e.name)).bind(2, std::string_view(e.target));
                        q.fault.bind(3, static_cast<std::int64_t>(e.active)).bind(4, e.t_s).exec();
                    } else if (e.kind == Event::Kind::stimulus) {
                        const bool readback = e.stimulus == engine::StimulusRecord::Kind::readback;
                        auto& st = q.stimulus;
                        st.bind(1, e.t_s).bind(2, std::string_view(e.name)).bind(3, std::string_view(e.quantity));
                        st.bind(4, std::string_view(engine::to_string(e.stimulus)));
                        if (readback) st.bind(5, e.commanded).bind(6, e.actual).bind(7, std::string_view(e.settle));
                        else st.bind_null(5).bind_null(6).bind_null(7);
                        st.bind(8, std::string_view(e.target)).exec();
                    } else {
                        const auto& t = e.health.transition;
                        q.health.bind(1, static_cast<std::int64_t>(e.health.parameter)).bind(2, t.t_s);
                        q.health.bind(3, validate::to_string(t.from)).bind(4, validate::to_string(t.to));
                        q.health.bind(5, validate::reasons_text(t.reasons)).exec();
                    }
                    events_written_.fetch_add(1, std::memory_order_relaxed);
                }));
                db_->exec("COMMIT");
                written_.fetch_add(n, std::memory_order_relaxed);
                committed_until_s_.store(until_s, std::memory_order_relaxed);
                frames_written_.fetch_add(frames, std::memory_order_relaxed);
                if (rows) batches_.fetch_add(1, std::memory_order_relaxed);
            } catch (const RecordError& e) {
                // Said once; the batch's rows are dropped and counted as such (disk full: the record ends here).
                const bool first = write_errors_.load(std::memory_order_relaxed) == 0;
                if (first) {
                    const std::lock_guard lock(failure_mutex_);
                    failure_ = e.what();
                }
                write_errors_.fetch_add(1, std::memory_order_release);
                if (first) {
                    std::cerr << "hilgate: record " << e.what() << ": the record ends here (t = "
                              << committed_until_s_.load(std::memory_order_relaxed) << " s); "
                              << (options_.stop_on_write_failure
                                      ? "the run stops ([record] on_write_failure = \"stop\")"
                                      : "the run goes on, its samples and frames counted as unwritten")
                              << std::endl;
                    if (options_.on_write_failure) options_.on_write_failure();
                }
                unwritten_.fetch_add(n, std::memory_order_relaxed);
                frames_unwritten_.fetch_add(frames, std::memory_order_relaxed);
                q.samples.discard();  // a failed batch is not retried half-written
                q.frames.discard();
                try {
                    db_->exec("ROLLBACK");
                } catch (const RecordError&) {
                }
            }
        }
        demote_writer_if_idle();
        if (rows >= options_.batch_rows) continue;  // more is waiting
        if (stopping && samples_.size() == 0 && events_.size() == 0 && frames_.size() == 0) return;
        std::unique_lock lock(wake_mutex_);
        wake_.wait_for(lock, interval, [&] {
            return (stop_.load(std::memory_order_acquire) && !stopping) || kick_.exchange(false);
        });
    }
}

void SqliteRecorder::write_end(const RunTotals& totals, const engine::Summary& summary, bool complete) {
    const RecorderCounters c = counters();
    Database& db = *db_;
    db.exec("BEGIN");
    auto counter = db.prepare("INSERT INTO counters VALUES(?, ?, ?)");
    const auto put_counter = [&](std::string_view scope, std::string_view name, std::uint64_t v) {
        counter.bind(1, scope).bind(2, name).bind(3, static_cast<std::int64_t>(v)).exec();
    };
    put_counter("recorder", "samples_queued", c.samples_queued);
    put_counter("recorder", "samples_written", c.samples_written);
    put_counter("recorder", "samples_dropped", c.samples_dropped);
    put_counter("recorder", "events_written", c.events_written);
    put_counter("recorder", "events_dropped", c.events_dropped);
    put_counter("recorder", "frames_queued", c.frames_queued);
    put_counter("recorder", "frames_written", c.frames_written);
    put_counter("recorder", "frames_dropped", c.frames_dropped);
    put_counter("recorder", "batches", c.batches);
    put_counter("recorder", "max_queue_fill", c.max_queue_fill);
    put_counter("recorder", "write_errors", c.write_errors);
    put_counter("recorder", "samples_unwritten", c.samples_unwritten);
    put_counter("recorder", "frames_unwritten", c.frames_unwritten);
    put_counter("recorder", "events_unwritten", c.events_unwritten);
    put_counter("recorder", "writer_promotions", c.writer_promotions);
    for (const auto& row : totals.counters) put_counter(row.scope, row.name, row.value);

    auto window = db.prepare("INSERT INTO fault_windows VALUES(?, ?, ?, ?, ?)");
    for (const auto& w : totals.windows) {
        window.bind(1, w.name).bind(2, w.target).bind(3, w.type).bind(4, w.start_s);
        std::isinf(w.end_s) ? window.bind_null(5) : window.bind(5, w.end_s);
        window.exec();
    }
    auto outcome = db.prepare("INSERT INTO outcomes VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const auto& o : summary.faults) {
        outcome.bind(1, o.fault.name).bind(2, o.fault.target).bind(3, o.fault.type).bind(4, o.parameter);
        outcome.bind(5, o.fault.start_s);
        std::isinf(o.fault.end_s) ? outcome.bind_null(6) : outcome.bind(6, o.fault.end_s);
        o.detected_s ? outcome.bind(7, *o.detected_s) : outcome.bind_null(7);
        o.recovered_s ? outcome.bind(8, *o.recovered_s) : outcome.bind_null(8);
        outcome.bind(9, o.reasons).exec();
    }
    auto alarm = db.prepare("INSERT INTO false_alarms VALUES(?, ?, ?)");
    for (const auto& a : summary.false_alarms)
        alarm.bind(1, a.parameter).bind(2, a.t_s).bind(3, a.reasons).exec();

    auto meta = db.prepare("INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)");
    const auto put = [&](std::string_view k, const std::string& v) { meta.bind(1, k).bind(2, v).exec(); };
    put("finished_utc_ns", std::to_string(engine::realtime_ns()));
    put("end_s", std::to_string(totals.end_s));
    put("interrupted", totals.interrupted ? "1" : "0");
    put("complete", complete ? "1" : "0");
    if (c.write_errors) put("record_ends_s", std::to_string(committed_until_s()));  // the first refused batch
    if (complete) {
        put("verdict", std::string(summary.verdict()));
        put("summary_text", summary.text());
        put("suspect_events", std::to_string(summary.suspect_events));
    }
    db.exec("COMMIT");
    db.exec("PRAGMA wal_checkpoint(TRUNCATE)");  // one self-contained file once the run is over
}

void add_parameter_counters(RunTotals& t, const std::vector<engine::Channel>& channels) {
    for (const auto& ch : channels) {
        const std::string scope = "parameter:" + ch.config().name;
        const auto& v = ch.validator().counters();
        for (const auto& [name, n] : {std::pair{"samples", v.samples},
                                      {"rejected", v.rejected},
                                      {"status_invalid", v.status_invalid},
                                      {"parity_errors", v.parity_errors},
                                      {"too_fast", v.too_fast},
                                      {"stale_events", v.stale_events},
                                      {"transitions", v.transitions},
                                      {"substituted", ch.substituted()},
                                      {"fused", ch.fused()}})
            t.counters.push_back({scope, name, n});
    }
}

RunTotals totals_of(const engine::Engine& e) {
    RunTotals t;
    t.end_s = e.now_s();
    t.interrupted = e.interrupted();
    t.windows = e.campaign().windows();
    t.counters.push_back({"engine", "model_steps", e.model_steps()});
    t.counters.push_back({"engine", "late_ticks", e.late_ticks()});
    t.counters.push_back({"engine", "held_ticks", e.held_ticks()});
    std::vector<engine::NamedCounter> counters;
    for (const auto& p : e.ports()) {
        const std::string scope = "bus:" + p->config().name;
        counters.clear();
        p->counters(counters);
        for (const auto& c : counters) t.counters.push_back({scope, std::string(c.name), c.value});
    }
    add_parameter_counters(t, e.channels());
    return t;
}

}  // namespace hilgate::record
