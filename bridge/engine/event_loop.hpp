#pragma once
// The one event loop: epoll over every device fd, timerfds for model ticks and status, a signalfd for a clean
// shutdown on SIGINT / SIGTERM. Handlers are registered once at start-up; nothing allocates per event.
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace hilgate::engine {

class EventLoop {
public:
    using Handler = std::function<void(std::uint32_t events)>;

    EventLoop();
    ~EventLoop();
    EventLoop(const EventLoop&) = delete;
    EventLoop& operator=(const EventLoop&) = delete;

    void add(int fd, std::uint32_t events, Handler handler);  // EPOLLIN etc.; throws on failure (start-up only)
    void remove(int fd);
    // A periodic timer; the handler gets the number of expirations since the last call (>1 when late).
    void every(std::int64_t period_ns, std::function<void(std::uint64_t expirations)> handler);
    // SIGINT / SIGTERM stop the loop instead of killing the process. Threads started before this call must
    // have them blocked too (block_stop_signals() first), or the kernel may deliver them to such a thread.
    void stop_on_signals();
    static void block_stop_signals();  // in the calling thread and every thread it starts afterwards
    // Called once after the handlers of each wake-up (output buffered during it is flushed here).
    void after_dispatch(std::function<void()> f) { after_dispatch_ = std::move(f); }
    void run();   // until stop()
    void stop() { running_ = false; }
    bool stopped_by_signal() const { return signalled_; }

private:
    struct Entry {
        int fd;
        Handler handler;
    };
    int epoll_ = -1;
    std::vector<std::unique_ptr<Entry>> entries_;
    std::vector<int> owned_fds_;  // timerfds and the signalfd
    std::function<void()> after_dispatch_;
    bool running_ = false;
    bool signalled_ = false;
};

std::int64_t monotonic_ns();
std::int64_t realtime_ns();

}  // namespace hilgate::engine
