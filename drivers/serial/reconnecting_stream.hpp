#pragma once
// Hot-unplug: a ByteStream that reopens its device with exponential backoff when it vanishes. While the
// device is away, fd() is -1, reads return 0 and writes are dropped and counted; the rest of the gateway goes
// on. The event loop re-registers fd() when generation() changes and calls poll() from a timer.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "drivers/serial/byte_stream.hpp"

namespace hilgate::serial {

struct Backoff {
    std::chrono::milliseconds initial{100};
    std::chrono::milliseconds max{5000};
    double factor = 2.0;
};

struct ReconnectCounters {
    std::uint64_t disconnects = 0;    // an open device went away
    std::uint64_t reopens = 0;        // successful opens after a disconnect or a failed first open
    std::uint64_t failed_opens = 0;   // attempts that failed (first open included)
    std::uint64_t bytes_dropped = 0;  // writes thrown away while the device was away
};

class ReconnectingStream final : public ByteStream {
  public:
    using Opener = std::function<tl::expected<std::unique_ptr<ByteStream>, IoError>()>;
    using Now = std::function<Clock::time_point()>;
    using Log = std::function<void(const std::string&)>;

    ReconnectingStream(std::string path, Opener opener, Backoff backoff = {}, Now now = Clock::now,
                       Log log = {});

    int fd() const override { return stream_ ? stream_->fd() : -1; }
    tl::expected<std::size_t, IoError> read(std::span<std::byte> out) override;
    tl::expected<std::size_t, IoError> write(std::span<const std::byte> in) override;
    std::string_view path() const override { return path_; }

    // Called with the fd of a stream that went away, just before it is closed (an event loop forgets it).
    void on_lost(std::function<void(int fd)> f) { on_lost_ = std::move(f); }
    // Takes a stream opened by the caller as the first open (a device that must be there at start-up).
    void adopt(std::unique_ptr<ByteStream> opened);
    // Tries to (re)open when an attempt is due; returns true when connected afterwards.
    bool poll();
    bool connected() const { return stream_ != nullptr; }
    Clock::time_point next_attempt() const { return next_attempt_; }
    std::uint64_t generation() const { return generation_; }  // +1 on every successful open
    const ReconnectCounters& counters() const { return counters_; }

  private:
    void lost(const IoError& error);

    std::string path_;
    Opener opener_;
    Backoff backoff_;
    Now now_;
    Log log_;
    std::function<void(int)> on_lost_;
    std::unique_ptr<ByteStream> stream_;
    Clock::time_point next_attempt_{};
    std::chrono::milliseconds delay_;
    std::uint64_t generation_ = 0;
    bool ever_opened_ = false;
    ReconnectCounters counters_;
};

}  // namespace hilgate::serial
