#pragma once
// Serves an emulated Instrument the way a real one is reached: on a raw TCP socket (one client at a time, a new
// connection replaces the old one, as a reconnecting driver expects) or on a tty / pty. Lines end with CR, LF
// or CRLF; replies get the profile's terminator. The instrument's clock is the monotonic clock times `speed`.
// `hilgate emulate testset`, the benchmarks and the tests share it.
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "bridge/stimulus/instrument.hpp"

namespace hilgate::stimulus {

class InstrumentServer {
  public:
    // Called for every line with its reply (if any), on the serving thread.
    using LineObserver = std::function<void(std::string_view line, const std::optional<std::string>& reply)>;
    InstrumentServer(Instrument& instrument, double speed = 1.0, LineObserver observer = {});
    ~InstrumentServer();
    InstrumentServer(const InstrumentServer&) = delete;
    InstrumentServer& operator=(const InstrumentServer&) = delete;

    // Listens on an IPv4 HOST:PORT (port 0 picks a free one); returns the port. Throws std::runtime_error.
    int listen_tcp(const std::string& endpoint);
    // Talks on an open tty / pty master instead (not owned).
    void serve_tty(int fd) { tty_ = fd; }
    // Until `stop` is set, or `duration_s` of instrument time passed (0: no limit).
    void run(const std::atomic<bool>& stop, double duration_s = 0);
    std::uint64_t lines() const { return lines_.load(); }

  private:
    bool on_bytes(int fd, std::string_view bytes);  // false: the reply could not be written
    double now() const;

    Instrument* instrument_;
    double speed_;
    LineObserver observer_;
    double start_s_;
    int listen_ = -1, tty_ = -1;
    std::string pending_;
    std::atomic<std::uint64_t> lines_{0};
};

// An emulated instrument served on 127.0.0.1 by a thread of this process (benchmarks and tests), keeping
// every line it was sent.
class BackgroundInstrument {
  public:
    explicit BackgroundInstrument(const std::string& profile, InstrumentSettings settings = {});
    ~BackgroundInstrument();
    int port() const { return port_; }
    std::vector<std::string> lines() const;

  private:
    Instrument instrument_;
    mutable std::mutex mutex_;
    std::vector<std::string> lines_;
    InstrumentServer server_;
    int port_;
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

}  // namespace hilgate::stimulus
