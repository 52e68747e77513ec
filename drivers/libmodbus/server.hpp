#pragma once
// A Modbus server that republishes parameters through a register map, over TCP and/or as an RTU slave.
//
// Threads: the TCP side runs its own thread with one epoll over the listening socket and every client (non-
// blocking sockets, requests framed by the MBAP length, so a slow or hostile client never stalls the others);
// the RTU slave runs its own thread on libmodbus's blocking modbus_receive. Both share one register image
// behind a mutex held only while a request is served or a value is set (microseconds), so the bridge can call
// set() from its event loop. Client writes (FC 5/6/15/16) come back to the bridge through written_fd().
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <vector>

#include <unistd.h>
#include <tl/expected.hpp>

#include "drivers/libmodbus/link.hpp"
#include "drivers/libmodbus/spsc_queue.hpp"
#include "drivers/modbus/register_image.hpp"
#include "drivers/modbus/request.hpp"

namespace hilgate::modbus {

// Modbus-level faults, switchable at run time; they apply to every request while set.
struct ServerFaults {
    std::uint8_t exception_code = 0;  // answer every request with this exception (0 = off)
    std::uint32_t delay_ms = 0;       // hold each response this long
    bool no_response = false;         // swallow requests (the client times out)
    bool frozen = false;              // set() is accepted but the served values stop changing
    bool corrupt_crc = false;         // RTU: send responses with a wrong CRC
};

struct TcpServerSettings {
    std::string bind = "127.0.0.1";
    int port = 502;  // 0 picks a free port (see tcp_port())
    int max_clients = 64;
};

struct RtuSlaveSettings {
    SerialLine line;
    int slave = 1;
};

struct ServerCounters {
    std::uint64_t requests = 0, responses = 0, exceptions = 0;  // exceptions include injected ones
    std::uint64_t swallowed = 0, delayed = 0, corrupted = 0;    // fault actions
    std::uint64_t bad_frames = 0;                               // TCP framing errors (connection closed)
    std::uint64_t rtu_errors = 0;                               // RTU receive errors (CRC, garbage)
    std::uint64_t clients_accepted = 0, clients_rejected = 0, clients_now = 0;
    std::uint64_t writes_dropped = 0;  // client writes not delivered because the queue was full
};

enum class SetError : std::uint8_t { unknown_name, codec };

struct WrittenValue {
    std::uint32_t entry = 0;  // index into map()
    double value = 0;
};

class ModbusServer {
  public:
    explicit ModbusServer(std::vector<MapEntry> map);
    ~ModbusServer();
    ModbusServer(const ModbusServer&) = delete;
    ModbusServer& operator=(const ModbusServer&) = delete;

    tl::expected<void, std::string> start_tcp(const TcpServerSettings& settings);
    tl::expected<void, std::string> start_rtu(const RtuSlaveSettings& settings);
    void stop();
    int tcp_port() const { return tcp_port_; }

    const std::vector<MapEntry>& map() const { return map_; }
    std::optional<std::uint32_t> index_of(std::string_view name) const;
    tl::expected<void, SetError> set(std::uint32_t entry, double value);
    tl::expected<void, SetError> set(std::string_view name, double value);
    tl::expected<void, SetError> set_string(std::string_view name, std::string_view text);
    // Publishes a status code in the entry named "<name>.status", when the map has one.
    tl::expected<void, SetError> set_status(std::string_view name, Status status);
    std::optional<double> get(std::string_view name) const;

    void set_faults(const ServerFaults& faults);
    ServerFaults faults() const;
    ServerCounters counters() const;

    // Readable (eventfd) when clients wrote values; drain them from the same thread that polls the fd.
    int written_fd() const { return written_fd_; }
    template <class F>
    std::size_t drain_written(F&& on_value) {
        std::uint64_t ignored;
        [[maybe_unused]] auto n = ::read(written_fd_, &ignored, sizeof ignored);
        std::size_t count = 0;
        while (auto w = written_.pop()) {
            on_value(map_[w->entry], w->value);
            ++count;
        }
        return count;
    }

    // Serves one request PDU under the lock, applying faults; used by both transports. Exposed for tests.
    struct Served {
        Reply reply;
        std::uint32_t delay_ms = 0;
        bool corrupt_crc = false;
    };
    Served serve(std::span<const std::uint8_t> pdu, PduBuffer& out);

  private:
    friend class TcpServerLoop;
    void notify_written(const Reply& reply);
    void rtu_loop(modbus_t* ctx, int slave);

    std::vector<MapEntry> map_;
    std::unordered_map<std::string, std::uint32_t> index_;
    mutable std::mutex mutex_;  // guards image_, faults_, counters_
    RegisterImage image_;
    ServerFaults faults_;
    ServerCounters counters_;
    SpscQueue<WrittenValue> written_{256};
    std::mutex written_push_;  // TCP and RTU threads both produce
    int written_fd_ = -1;
    int stop_fd_ = -1;
    int tcp_port_ = 0;
    std::atomic<bool> stopping_{false};
    std::unique_ptr<class TcpServerLoop> tcp_;
    std::thread tcp_thread_, rtu_thread_;
    modbus_t* tcp_ctx_ = nullptr;
    modbus_t* rtu_ctx_ = nullptr;
};

}  // namespace hilgate::modbus
