#pragma once
// Polling Modbus devices without blocking the bridge's event loop. libmodbus is blocking, so each link (a TCP
// endpoint or a serial line) gets one worker thread; devices on the same RTU line share it and are polled in
// turn. Workers deliver decoded values through one bounded SPSC queue per link and wake the loop through one
// eventfd (fd()); a full queue drops the value and counts it. Times are CLOCK_MONOTONIC nanoseconds.
//
// Per device: slave id, default period (per-entry period_ms overrides), block merging, response and byte
// timeouts, retries. Timeouts, CRC errors and exception responses are counted per device; after `stale_after`
// failed polls in a row the device is marked stale (its values are delivered once with Status::stale), and it
// is retried with exponential backoff (a TCP connection is closed and re-opened) while other devices keep
// their schedule.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <unistd.h>
#include <tl/expected.hpp>

#include "drivers/libmodbus/link.hpp"
#include "drivers/libmodbus/spsc_queue.hpp"
#include "drivers/modbus/blocks.hpp"
#include "drivers/modbus/register_map.hpp"

namespace hilgate::modbus {

struct DeviceSettings {
    std::string name;
    Link link;
    int slave = 1;
    std::uint32_t period_ms = 100;
    std::uint32_t response_timeout_ms = 500;
    std::uint32_t byte_timeout_ms = 100;
    int retries = 1;      // extra attempts after a timeout / CRC error (not after an exception response)
    int stale_after = 3;  // failed polls in a row
    std::uint32_t backoff_min_ms = 250, backoff_max_ms = 8000;
    bool write_multiple = false;  // FC 15/16 even for one coil/register (some devices refuse FC 5/6)
    int realtime_priority = 0;    // SCHED_FIFO priority for the link's worker (1..99; 0 = normal scheduling)
    BlockLimits limits;
    std::vector<MapEntry> map;
};

struct PollResult {
    std::uint32_t device = 0;  // index returned by add_device
    std::uint32_t entry = 0;   // index into that device's map
    std::string_view name;     // points into the poller's copy of the map
    double value = 0;
    Status status = Status::ok;
    std::uint8_t exception_code = 0;  // with Status::exception
    std::int64_t t_capture_ns = 0;    // when the response was complete
    std::int64_t t_request_ns = 0;    // when the request went out (its jitter is the schedule's own)
};

struct DeviceCounters {
    std::uint64_t polls = 0, ok = 0;
    std::uint64_t exceptions = 0, timeouts = 0, crc_errors = 0, other_errors = 0;
    std::uint64_t retries = 0, reconnects = 0, connect_failures = 0;
    std::uint64_t overruns = 0;  // a block's deadline passed before the previous poll finished
    std::uint64_t queue_dropped = 0;
    std::uint64_t writes_ok = 0, writes_failed = 0;
    bool stale = false;
    bool realtime = false;  // its worker runs at the realtime_priority asked for (SCHED_FIFO was permitted)
    std::int64_t last_ok_ns = 0;
};

class LinkWorker;

class ModbusPoller {
  public:
    explicit ModbusPoller(std::size_t queue_capacity = 4096);
    ~ModbusPoller();
    ModbusPoller(const ModbusPoller&) = delete;
    ModbusPoller& operator=(const ModbusPoller&) = delete;

    // Before start(): validates the map and plans its blocks.
    tl::expected<std::uint32_t, std::string> add_device(DeviceSettings settings);
    void start();
    void stop();

    int fd() const { return event_fd_; }
    // Pops everything delivered so far; call from the loop when fd() is readable.
    template <class F>
    std::size_t drain(F&& on_result) {
        std::uint64_t ignored;
        [[maybe_unused]] auto n = ::read(event_fd_, &ignored, sizeof ignored);
        std::size_t count = 0;
        for (auto* queue : queues_)
            while (auto r = queue->pop()) {
                on_result(*r);
                ++count;
            }
        return count;
    }

    // Queues a write (FC 5/6/15/16; bit fields read-modify-write) for the device's worker. Single caller
    // thread.
    tl::expected<void, std::string> write(std::uint32_t device, std::string_view name, double value);

    DeviceCounters counters(std::uint32_t device) const;
    const DeviceSettings& device(std::uint32_t device) const;
    std::size_t device_count() const;

  private:
    std::vector<SpscQueue<PollResult>*> queues_;  // one per link worker, filled by start(): drain() allocates nothing

    std::size_t queue_capacity_;
    int event_fd_ = -1;
    std::vector<std::unique_ptr<LinkWorker>> workers_;
    struct DeviceRef {
        LinkWorker* worker;
        std::uint32_t local;
    };
    std::vector<DeviceRef> devices_;
    bool started_ = false;
};

}  // namespace hilgate::modbus
