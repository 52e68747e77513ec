#include "drivers/serial/reconnecting_stream.hpp"

#include <algorithm>
#include <iostream>

namespace hilgate::serial {

ReconnectingStream::ReconnectingStream(std::string path, Opener opener, Backoff backoff, Now now, Log log)
    : path_(std::move(path)),
      opener_(std::move(opener)),
      backoff_(backoff),
      now_(std::move(now)),
      log_(log ? std::move(log)
               : Log([](const std::string& line) { std::cerr << "hilgate: " << line << '\n'; })),
      delay_(backoff.initial) {
    next_attempt_ = now_();
}

void ReconnectingStream::adopt(std::unique_ptr<ByteStream> opened) {
    stream_ = std::move(opened);
    ++generation_;
    ever_opened_ = true;
    delay_ = backoff_.initial;
}

bool ReconnectingStream::poll() {
    if (stream_) return true;
    const auto now = now_();
    if (now < next_attempt_) return false;
    auto opened = opener_();
    if (!opened) {
        ++counters_.failed_opens;
        next_attempt_ = now + delay_;
        delay_ = std::min(backoff_.max, std::chrono::milliseconds(static_cast<std::int64_t>(
                                            static_cast<double>(delay_.count()) * backoff_.factor)));
        return false;
    }
    stream_ = std::move(*opened);
    ++generation_;
    if (ever_opened_ || counters_.failed_opens > 0) {
        ++counters_.reopens;
        log_("serial " + path_ + ": reopened (disconnects " + std::to_string(counters_.disconnects) + ")");
    }
    ever_opened_ = true;
    delay_ = backoff_.initial;
    return true;
}

void ReconnectingStream::lost(const IoError& error) {
    if (on_lost_) on_lost_(stream_->fd());
    stream_.reset();
    ++counters_.disconnects;
    next_attempt_ = now_() + delay_;
    log_("serial " + path_ + ": " + error.message + "; reopening with backoff from " +
         std::to_string(delay_.count()) + " ms");
}

tl::expected<std::size_t, IoError> ReconnectingStream::read(std::span<std::byte> out) {
    if (!poll()) return 0;
    auto got = stream_->read(out);
    if (got) return got;
    if (got.error().kind != IoErrorKind::disconnected) return got;
    lost(got.error());
    return 0;
}

tl::expected<std::size_t, IoError> ReconnectingStream::write(std::span<const std::byte> in) {
    if (!poll()) {
        counters_.bytes_dropped += in.size();
        return in.size();  // gone: dropped and counted, so writers keep their pace
    }
    auto done = stream_->write(in);
    if (done || done.error().kind != IoErrorKind::disconnected) return done;
    lost(done.error());
    counters_.bytes_dropped += in.size();
    return in.size();
}

}  // namespace hilgate::serial
