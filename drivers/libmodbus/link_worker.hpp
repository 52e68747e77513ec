#pragma once
// One thread per Modbus link: owns the libmodbus context, runs every block of every device on the link at its
// deadline, and hands decoded values to the bridge. Internal to ModbusPoller.
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "drivers/libmodbus/poller.hpp"

namespace hilgate::modbus {

struct WriteCommand {
    std::uint32_t device = 0;  // local index on this link
    std::uint32_t entry = 0;
    double value = 0;
};

class LinkWorker {
  public:
    LinkWorker(Link link, int event_fd, std::size_t capacity);
    ~LinkWorker();
    bool serves(const Link& link) const;
    std::uint32_t add(DeviceSettings settings, std::vector<Block> blocks);
    void start();
    void stop();
    SpscQueue<PollResult>& results() { return results_; }
    bool enqueue_write(const WriteCommand& command);
    DeviceCounters counters(std::uint32_t device) const;
    const DeviceSettings& settings(std::uint32_t device) const { return devices_[device].settings; }
    void set_global_index(std::uint32_t device, std::uint32_t global) { devices_[device].global = global; }

  private:
    enum class Outcome : std::uint8_t { ok, exception, timeout, crc, other, link_down };
    struct Device {
        DeviceSettings settings;
        std::vector<Block> blocks;
        std::vector<std::int64_t> next_due_ns;
        std::uint32_t global = 0;
        int failures = 0;
        std::uint32_t backoff_ms = 0;
        DeviceCounters counters;
    };

    void run();
    bool wait_until(std::int64_t deadline_ns);  // false when stopping
    Outcome connect();
    Outcome request(Device& d, const Block& b, std::uint16_t* regs, std::uint8_t& exception);
    void poll(Device& d, std::size_t block);
    void on_failure(Device& d, std::int64_t now);
    void deliver(Device& d, const Block& b, const std::uint16_t* regs, Status status, std::uint8_t exception,
                 std::int64_t t_ns, std::int64_t t_request_ns = 0);
    void run_writes();
    Outcome write(Device& d, const WriteCommand& command);
    void count(Device& d, Outcome outcome);
    void disconnect();

    Link link_;
    int event_fd_;
    int wake_fd_;
    std::thread thread_;
    std::vector<Device> devices_;
    SpscQueue<PollResult> results_;
    SpscQueue<WriteCommand> writes_{64};
    mutable std::mutex counters_mutex_;
    modbus_t* ctx_ = nullptr;
    bool connected_ = false;
    bool ever_connected_ = false;
    std::atomic<bool> stopping_{false};
    std::atomic<bool> realtime_ok_{false};

  public:
};

std::int64_t monotonic_ns();

}  // namespace hilgate::modbus
