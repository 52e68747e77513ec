#include "drivers/libmodbus/link_worker.hpp"

#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/eventfd.h>
#include <sys/prctl.h>
#include <time.h>

#include <modbus/modbus.h>
#include <algorithm>
#include <cerrno>

#include "drivers/sched/placement.hpp"

namespace hilgate::modbus {

std::int64_t monotonic_ns() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

LinkWorker::LinkWorker(Link link, int event_fd, std::size_t capacity)
    : link_(std::move(link)),
      event_fd_(event_fd),
      wake_fd_(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)),
      results_(capacity) {}

LinkWorker::~LinkWorker() {
    stop();
    if (ctx_) modbus_free(ctx_);
    ::close(wake_fd_);
}

bool LinkWorker::serves(const Link& link) const {
    if (link_.index() != link.index()) return false;
    if (const auto* s = std::get_if<SerialLine>(&link))
        return std::get<SerialLine>(link_).device == s->device;
    const auto& a = std::get<TcpEndpoint>(link_);
    const auto& b = std::get<TcpEndpoint>(link);
    return a.host == b.host && a.port == b.port;
}

std::uint32_t LinkWorker::add(DeviceSettings settings, std::vector<Block> blocks) {
    Device d;
    d.settings = std::move(settings);
    d.blocks = std::move(blocks);
    d.next_due_ns.assign(d.blocks.size(), 0);
    devices_.push_back(std::move(d));
    return static_cast<std::uint32_t>(devices_.size() - 1);
}

void LinkWorker::start() {
    thread_ = std::thread([this] {
        sched::enter_worker_thread("hg-modbus-poll");
        run();
    });
}

void LinkWorker::stop() {
    if (!thread_.joinable()) return;
    stopping_ = true;
    const std::uint64_t one = 1;
    [[maybe_unused]] auto n = ::write(wake_fd_, &one, sizeof one);
    thread_.join();
    disconnect();
}

bool LinkWorker::enqueue_write(const WriteCommand& command) {
    if (!writes_.push(command)) return false;
    const std::uint64_t one = 1;
    [[maybe_unused]] auto n = ::write(wake_fd_, &one, sizeof one);
    return true;
}

DeviceCounters LinkWorker::counters(std::uint32_t device) const {
    const std::lock_guard lock(counters_mutex_);
    DeviceCounters c = devices_[device].counters;
    c.realtime = realtime_ok_;
    return c;
}

bool LinkWorker::wait_until(std::int64_t deadline_ns) {
    for (;;) {
        if (stopping_) return false;
        const std::int64_t left = deadline_ns - monotonic_ns();
        if (left <= 0) return true;
        const timespec ts{left / 1'000'000'000, left % 1'000'000'000};
        pollfd p{wake_fd_, POLLIN, 0};
        if (ppoll(&p, 1, &ts, nullptr) > 0) {
            std::uint64_t ignored;
            [[maybe_unused]] auto n = ::read(wake_fd_, &ignored, sizeof ignored);
            run_writes();
        }
    }
}

void LinkWorker::run() {
    prctl(PR_SET_TIMERSLACK, 1UL);  // the default 50 us slack would show up as poll jitter
    int priority = 0;
    for (const auto& d : devices_) priority = std::max(priority, d.settings.realtime_priority);
    if (priority > 0) realtime_ok_ = sched::set_fifo_priority(std::min(priority, 99)).has_value();
    auto ctx = new_context(link_);
    if (!ctx) return;
    ctx_ = *ctx;
    const std::int64_t t0 = monotonic_ns();
    for (auto& d : devices_) std::fill(d.next_due_ns.begin(), d.next_due_ns.end(), t0);
    while (!stopping_) {
        Device* next = nullptr;
        std::size_t block = 0;
        for (auto& d : devices_)
            for (std::size_t b = 0; b < d.blocks.size(); ++b)
                if (!next || d.next_due_ns[b] < next->next_due_ns[block]) next = &d, block = b;
        if (!next) return;
        if (!wait_until(next->next_due_ns[block])) return;
        poll(*next, block);
    }
}

LinkWorker::Outcome LinkWorker::connect() {
    if (connected_) return Outcome::ok;
    modbus_set_error_recovery(ctx_, MODBUS_ERROR_RECOVERY_NONE);
    if (modbus_connect(ctx_) != 0) return Outcome::link_down;
    if (!apply_serial_mode(ctx_, link_)) {
        modbus_close(ctx_);
        return Outcome::link_down;
    }
    connected_ = true;
    if (ever_connected_) {
        const std::lock_guard lock(counters_mutex_);
        for (auto& d : devices_) ++d.counters.reconnects;
    }
    ever_connected_ = true;
    return Outcome::ok;
}

void LinkWorker::disconnect() {
    if (!connected_) return;
    modbus_close(ctx_);
    connected_ = false;
}

LinkWorker::Outcome LinkWorker::request(Device& d, const Block& b, std::uint16_t* regs,
                                        std::uint8_t& exception) {
    if (connect() != Outcome::ok) return Outcome::link_down;
    const auto& s = d.settings;
    modbus_set_slave(ctx_, s.slave);
    modbus_set_response_timeout(ctx_, s.response_timeout_ms / 1000, (s.response_timeout_ms % 1000) * 1000);
    modbus_set_byte_timeout(ctx_, s.byte_timeout_ms / 1000, (s.byte_timeout_ms % 1000) * 1000);
    int rc = -1;
    std::uint8_t bits[MODBUS_MAX_READ_BITS];
    switch (b.table) {
        case Table::coil:
            rc = modbus_read_bits(ctx_, b.address, b.count, bits);
            break;
        case Table::discrete:
            rc = modbus_read_input_bits(ctx_, b.address, b.count, bits);
            break;
        case Table::input:
            rc = modbus_read_input_registers(ctx_, b.address, b.count, regs);
            break;
        case Table::holding:
            rc = modbus_read_registers(ctx_, b.address, b.count, regs);
            break;
    }
    if (rc == b.count) {
        if (is_bit_table(b.table)) std::copy_n(bits, b.count, regs);
        return Outcome::ok;
    }
    const int err = errno;
    switch (classify(err)) {
        case Failure::exception:
            exception = static_cast<std::uint8_t>(exception_code(err));
            return Outcome::exception;
        case Failure::timeout:
        case Failure::crc:
            modbus_flush(ctx_);  // a late answer must not be read as the answer to the next request
            return err == ETIMEDOUT ? Outcome::timeout : Outcome::crc;
        case Failure::link_down:
            disconnect();
            return Outcome::link_down;
        case Failure::other:
            break;
    }
    modbus_flush(ctx_);
    return Outcome::other;
}

void LinkWorker::count(Device& d, Outcome outcome) {
    const std::lock_guard lock(counters_mutex_);
    auto& c = d.counters;
    switch (outcome) {
        case Outcome::ok:
            ++c.ok;
            break;
        case Outcome::exception:
            ++c.exceptions;
            break;
        case Outcome::timeout:
            ++c.timeouts;
            break;
        case Outcome::crc:
            ++c.crc_errors;
            break;
        case Outcome::other:
            ++c.other_errors;
            break;
        case Outcome::link_down:
            ++c.connect_failures;
            break;
    }
}

void LinkWorker::poll(Device& d, std::size_t block) {
    const Block& b = d.blocks[block];
    std::uint16_t regs[MODBUS_MAX_READ_BITS];
    std::uint8_t exception = 0;
    Outcome outcome = Outcome::other;
    const std::int64_t t_request = monotonic_ns();
    for (int attempt = 0; attempt <= d.settings.retries; ++attempt) {
        if (attempt > 0) {
            const std::lock_guard lock(counters_mutex_);
            ++d.counters.retries;
        }
        {
            const std::lock_guard lock(counters_mutex_);
            ++d.counters.polls;
        }
        outcome = request(d, b, regs, exception);
        count(d, outcome);
        if (outcome == Outcome::ok || outcome == Outcome::exception || outcome == Outcome::link_down) break;
    }
    const std::int64_t now = monotonic_ns();
    if (outcome == Outcome::ok || outcome == Outcome::exception) {
        d.failures = 0;
        d.backoff_ms = 0;
        {
            const std::lock_guard lock(counters_mutex_);
            d.counters.stale = false;
            if (outcome == Outcome::ok) d.counters.last_ok_ns = now;
        }
        deliver(d, b, regs, outcome == Outcome::ok ? Status::ok : Status::exception, exception, now,
                t_request);
        const std::int64_t period = std::int64_t{b.period_ms} * 1'000'000;
        d.next_due_ns[block] += period;
        if (d.next_due_ns[block] <= now) {  // overrun: keep the phase, skip the missed slots
            const std::lock_guard lock(counters_mutex_);
            ++d.counters.overruns;
            d.next_due_ns[block] += ((now - d.next_due_ns[block]) / period + 1) * period;
        }
        return;
    }
    if (d.failures + 1 < d.settings.stale_after)
        deliver(d, b, nullptr, outcome == Outcome::crc ? Status::crc_error : Status::timeout, 0, now,
                t_request);
    on_failure(d, now);
}

void LinkWorker::on_failure(Device& d, std::int64_t now) {
    ++d.failures;
    bool became_stale = false;
    if (d.failures >= d.settings.stale_after) {
        const std::lock_guard lock(counters_mutex_);
        became_stale = !d.counters.stale;
        d.counters.stale = true;
    }
    if (became_stale)
        for (const auto& b : d.blocks) deliver(d, b, nullptr, Status::stale, 0, now);
    const bool stale = d.failures >= d.settings.stale_after;
    if (!stale) {
        for (std::size_t i = 0; i < d.blocks.size(); ++i)
            d.next_due_ns[i] =
                std::max(d.next_due_ns[i], now) + std::int64_t{d.blocks[i].period_ms} * 1'000'000;
        return;
    }
    d.backoff_ms =
        d.backoff_ms ? std::min(2 * d.backoff_ms, d.settings.backoff_max_ms) : d.settings.backoff_min_ms;
    for (auto& due : d.next_due_ns) due = now + std::int64_t{d.backoff_ms} * 1'000'000;
    // A TCP peer that stopped answering gets a fresh connection once every device on the link is stale.
    const bool all_stale = std::all_of(devices_.begin(), devices_.end(),
                                       [&](const Device& x) { return x.failures >= x.settings.stale_after; });
    if (all_stale && std::holds_alternative<TcpEndpoint>(link_)) disconnect();
}

void LinkWorker::deliver(Device& d, const Block& b, const std::uint16_t* regs, Status status,
                         std::uint8_t exception, std::int64_t t_ns, std::int64_t t_request_ns) {
    std::uint64_t dropped = 0;
    for (const std::uint32_t i : b.entries) {
        const MapEntry& e = d.settings.map[i];
        PollResult r{d.global, i, e.name, 0.0, status, exception, t_ns, t_request_ns};
        if (status == Status::ok && e.type != ValueType::string) {
            const std::size_t n = std::max<std::uint16_t>(register_count(e), 1);
            const auto value = decode(e, std::span<const std::uint16_t>(regs + (e.address - b.address), n));
            if (value) {
                r.value = *value;
            } else {
                r.status = Status::decode_error;
            }
        }
        if (!results_.push(r)) ++dropped;
    }
    if (dropped) {
        const std::lock_guard lock(counters_mutex_);
        d.counters.queue_dropped += dropped;
    }
    const std::uint64_t one = 1;
    [[maybe_unused]] auto n = ::write(event_fd_, &one, sizeof one);
}

void LinkWorker::run_writes() {
    while (auto command = writes_.pop()) {
        Device& d = devices_[command->device];
        const Outcome outcome = write(d, *command);
        const std::lock_guard lock(counters_mutex_);
        ++(outcome == Outcome::ok ? d.counters.writes_ok : d.counters.writes_failed);
    }
}

LinkWorker::Outcome LinkWorker::write(Device& d, const WriteCommand& command) {
    if (connect() != Outcome::ok) return Outcome::link_down;
    const MapEntry& e = d.settings.map[command.entry];
    modbus_set_slave(ctx_, d.settings.slave);
    std::uint16_t regs[4] = {0, 0, 0, 0};
    const int n = std::max<int>(register_count(e), 1);
    if (e.type == ValueType::bits && modbus_read_registers(ctx_, e.address, 1, regs) != 1)
        return Outcome::other;
    if (!encode(e, command.value, std::span(regs, static_cast<std::size_t>(n)))) return Outcome::other;
    int rc = -1;
    if (e.table == Table::coil) {
        const std::uint8_t bit = regs[0] ? 1 : 0;
        rc = d.settings.write_multiple ? modbus_write_bits(ctx_, e.address, 1, &bit)
                                       : modbus_write_bit(ctx_, e.address, bit);
    } else if (n == 1 && !d.settings.write_multiple) {
        rc = modbus_write_register(ctx_, e.address, regs[0]);
    } else {
        rc = modbus_write_registers(ctx_, e.address, n, regs);
    }
    return rc == -1 ? Outcome::other : Outcome::ok;
}

}  // namespace hilgate::modbus
