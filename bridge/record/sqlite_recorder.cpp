#include "bridge/record/sqlite_recorder.hpp"

#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <thread>

#include "bridge/engine/event_loop.hpp"
#include "bridge/record/fixed_text.hpp"
#include "bridge/record/schema.hpp"
#include "bridge/record/sqlite_db.hpp"
#include "drivers/sched/placement.hpp"

namespace hilgate::record {

namespace {

std::string spec_text(const toml::table& spec, std::string_view key) {
    const auto node = spec[key];
    if (const auto* s = node.as_string()) return s->get();
    if (const auto* i = node.as_integer()) return std::to_string(i->get());
    return "";
}

void write_start(Database& db, const config::BridgeConfig& config) {
    db.exec("PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL;");
    db.exec(kSchemaSql);
    db.exec("BEGIN");
    auto meta = db.prepare("INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)");
    const auto put = [&](std::string_view k, const std::string& v) { meta.bind(1, k).bind(2, v).exec(); };
    put("schema_version", std::to_string(kSchemaVersion));
    put("hilgate_version", HILGATE_VERSION_STRING);
    put("bench", config.bench.name);
    put("seed", std::to_string(config.bench.seed));
    put("config_path", config.path);
    put("started_utc_ns", std::to_string(engine::realtime_ns()));
    put("complete", "0");
    std::ostringstream text;
    text << config.document;
    db.prepare("INSERT INTO config(path, text) VALUES(?, ?)").bind(1, config.path).bind(2, text.str()).exec();
    auto param = db.prepare("INSERT INTO parameters VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (std::size_t i = 0; i < config.parameters.size(); ++i) {
        const auto& p = config.parameters[i];
        std::string bus, kind, label;
        if (p.source) {
            bus = p.source->bus;
            if (const auto* b = config::find_bus(config, bus)) kind = config::to_string(b->kind);
            for (const char* key : {"label", "id", "address"})
                if (label.empty()) label = spec_text(p.source->spec, key);
        }
        param.bind(1, static_cast<std::int64_t>(i)).bind(2, p.name).bind(3, p.model);
        param.bind(4, p.model.substr(0, p.model.find('.'))).bind(5, p.unit);
        param.bind(6, static_cast<std::int64_t>(p.circular)).bind(7, bus).bind(8, kind).bind(9, label);
        param.bind(10, p.validation.gate_sigma)
            .bind(11, p.validation.confirm_s)
            .bind(12, p.validation.recover_s);
        param.exec();
    }
    auto bus = db.prepare("INSERT INTO buses VALUES(?, ?, ?, ?)");
    for (std::size_t i = 0; i < config.buses.size(); ++i) {
        const auto& b = config.buses[i];
        bus.bind(1, static_cast<std::int64_t>(i)).bind(2, b.name).bind(3, config::to_string(b.kind));
        bus.bind(4, b.extra["interface"].value_or(b.pty.empty() ? b.port : b.pty)).exec();
    }
    db.exec("COMMIT");
}

}  // namespace

std::unique_ptr<SqliteRecorder> SqliteRecorder::open(const std::string& path,
                                                     const config::BridgeConfig& config,
                                                     RecorderOptions options) {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
    auto db = std::make_unique<Database>(path, Database::Mode::create);
    write_start(*db, config);
    return std::unique_ptr<SqliteRecorder>(
        new SqliteRecorder(std::move(db), path, config.parameters.size(), options));
}

SqliteRecorder::SqliteRecorder(std::unique_ptr<Database> db, std::string path, std::size_t parameters,
                               RecorderOptions options)
    : db_(std::move(db)),
      path_(std::move(path)),
      options_(options),
      samples_(options.sample_capacity),
      events_(options.event_capacity),
      frames_(options.frame_capacity) {
    auto q = db_->prepare("SELECT name FROM parameters ORDER BY idx");
    while (q.step()) names_.push_back(q.text(0));
    names_.resize(parameters);
    writer_ = std::thread([this] {
        sched::enter_worker_thread("hg-record");
        writer_loop();
    });
}

SqliteRecorder::~SqliteRecorder() {
    if (finished_) return;
    finished_ = true;
    try {
        stop_writer();
        write_end(RunTotals{}, engine::Summary{}, false);  // the recorder's counters, no verdict
    } catch (const std::exception&) {
        stop_writer();  // the committed batches stay readable
    }
}

template <typename T>
bool SqliteRecorder::push_or_wait(SpscRing<T>& ring, const T& v) {
    if (ring.push(v)) return true;
    if (!options_.wait_when_full) return false;
    do {
        kick();
        std::this_thread::sleep_for(std::chrono::microseconds(50));
    } while (!ring.push(v));
    return true;
}

void SqliteRecorder::on_sample(const engine::SampleRecord& s) {
    if (!push_or_wait(samples_, s)) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        return;
    }
    queued_.fetch_add(1, std::memory_order_relaxed);
    const std::size_t fill = samples_.size();
    if (fill > max_fill_.load(std::memory_order_relaxed)) max_fill_.store(fill, std::memory_order_relaxed);
    if (fill == options_.batch_rows) kick();  // a full batch is waiting: no need to sit out the interval
    if (fill > samples_.capacity() / 2) promote_writer();
}

void SqliteRecorder::promote_writer() {
    if (!background() || promoted_.exchange(true, std::memory_order_acq_rel)) return;
    sched::set_policy(writer_.native_handle(), SCHED_OTHER);  // one syscall per crossing
    promotions_.fetch_add(1, std::memory_order_relaxed);
}

void SqliteRecorder::on_health(const engine::HealthEvent& e) {
    Event ev;
    ev.health = e;
    ev.t_s = e.transition.t_s;
    if (!push_or_wait(events_, ev)) events_dropped_.fetch_add(1, std::memory_order_relaxed);
}

void SqliteRecorder::on_fault(std::string_view name, std::string_view target, bool active, double t_s) {
    Event ev;
    ev.kind = Event::Kind::fault;
    ev.active = active;
    ev.t_s = t_s;
    copy_fixed(ev.name, name);
    copy_fixed(ev.target, target);
    if (!push_or_wait(events_, ev)) events_dropped_.fetch_add(1, std::memory_order_relaxed);
}

void SqliteRecorder::on_stimulus(const engine::StimulusRecord& r) {
    Event ev;
    ev.kind = Event::Kind::stimulus;
    ev.t_s = r.t_s;
    ev.stimulus = r.kind;
    ev.commanded = r.commanded;
    ev.actual = r.actual;
    copy_fixed(ev.name, r.device);
    copy_fixed(ev.target, r.text);
    copy_fixed(ev.quantity, r.quantity);
    copy_fixed(ev.settle, r.settle);
    if (!push_or_wait(events_, ev)) events_dropped_.fetch_add(1, std::memory_order_relaxed);
}

void SqliteRecorder::on_frame(const engine::FrameRecord& f) {
    if (!push_or_wait(frames_, f)) {
        frames_dropped_.fetch_add(1, std::memory_order_relaxed);
        return;
    }
    frames_queued_.fetch_add(1, std::memory_order_relaxed);
    const std::size_t fill = frames_.size();
    if (fill == options_.batch_rows) kick();
    if (fill > frames_.capacity() / 2) promote_writer();
}

RecorderCounters SqliteRecorder::counters() const {
    RecorderCounters c;
    c.samples_queued = queued_.load();
    c.samples_dropped = dropped_.load();
    c.events_dropped = events_dropped_.load();
    c.samples_written = written_.load();
    c.events_written = events_written_.load();
    c.frames_queued = frames_queued_.load();
    c.frames_dropped = frames_dropped_.load();
    c.frames_written = frames_written_.load();
    c.batches = batches_.load();
    c.max_queue_fill = max_fill_.load();
    c.write_errors = write_errors_.load();
    c.writer_promotions = promotions_.load();
    c.samples_unwritten = unwritten_.load();
    c.frames_unwritten = frames_unwritten_.load();
    c.events_unwritten = events_unwritten_.load();
    return c;
}

std::string SqliteRecorder::failure() const {
    const std::lock_guard lock(failure_mutex_);
    return failure_;
}

bool SqliteRecorder::status(engine::ObserverStatus& out) const {
    const RecorderCounters c = counters();
    out.name = "record";
    out.state = c.write_errors ? "failed" : "recording";
    out.error = failure();
    out.texts = {{"on_write_failure", options_.stop_on_write_failure ? "stop" : "continue"}};
    out.values = {{"committed_until_s", committed_until_s()}};
    out.counters = {{"samples_written", c.samples_written},     {"samples_unwritten", c.samples_unwritten},
                    {"samples_dropped", c.samples_dropped},     {"frames_written", c.frames_written},
                    {"frames_unwritten", c.frames_unwritten}, {"frames_dropped", c.frames_dropped},
                    {"events_unwritten", c.events_unwritten}, {"write_errors", c.write_errors}};
    return true;
}

void SqliteRecorder::stop_writer() {
    if (!writer_.joinable()) return;
    {
        const std::lock_guard lock(wake_mutex_);
        stop_.store(true, std::memory_order_release);
    }
    if (background())  // the run is over: the last batches are written at normal priority, not starved
        sched::set_policy(writer_.native_handle(), SCHED_OTHER);
    wake_.notify_one();
    writer_.join();
}

void SqliteRecorder::finish(const engine::Engine& e, const engine::Summary& summary) {
    finish(totals_of(e), summary);
}

void SqliteRecorder::finish(const RunTotals& totals, const engine::Summary& summary) {
    if (finished_) return;
    finished_ = true;
    stop_writer();
    write_end(totals, summary, write_errors_.load() == 0);  // a record with a hole is not complete
}

}  // namespace hilgate::record
