#pragma once
// The TCP side of ModbusServer: one thread, one epoll, non-blocking sockets, one MBAP framer per client.
#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "drivers/modbus/framing.hpp"

namespace hilgate::modbus {

class ModbusServer;

class TcpServerLoop {
  public:
    TcpServerLoop(ModbusServer& server, int listen_fd, int stop_fd, int max_clients);
    ~TcpServerLoop();
    void run();

  private:
    using Clock = std::chrono::steady_clock;
    struct Client {
        int fd = -1;
        MbapFramer framer;
        std::array<std::uint8_t, kMaxTcpAdu> out{};
        std::size_t out_len = 0, out_sent = 0;  // a response the socket has not taken yet
        Clock::time_point due{};                // a delayed response waits in `out` until then
        bool delayed = false;
    };

    void accept_clients();
    void on_readable(Client& c);
    void pump(Client& c);  // serves buffered requests until one blocks (delay or a full socket)
    bool flush(Client& c);
    void close_client(Client& c);
    void arm(Client& c, bool want_read, bool want_write);
    int next_timeout_ms() const;
    void fire_due();

    ModbusServer& server_;
    int listen_fd_, stop_fd_, epoll_fd_;
    int max_clients_;
    std::vector<std::unique_ptr<Client>> clients_;
};

}  // namespace hilgate::modbus
