#pragma once
// The console's memory of the stream: the last N encoded frames (10 minutes at the stream rate), oldest
// overwritten, each with a sequence number. Every client reads with its own cursor, so a slow one holds
// nobody back: a late joiner starts at the oldest frame kept, and a live client that falls further behind
// than `max_lag` frames jumps to the newest (counted as skipped): decimated, never waited for. Not
// thread-safe by itself: the server guards it with its mutex, off the frame path.
#include <cstdint>
#include <string>
#include <vector>

namespace hilgate::web {

// Every health and fault edge of the run, as sent to each client that connects, up to `limit`; the ones
// after it are neither kept nor sent, and counted (the web observer's `edges_not_kept` in ctl status).
// Guarded like StreamHistory.
class EdgeLog {
  public:
    explicit EdgeLog(std::size_t limit) : limit_(limit) {}
    void add(std::string edge) {
        if (edges_.size() < limit_) edges_.push_back(std::move(edge));
        else ++not_kept_;
    }
    std::size_t size() const { return edges_.size(); }
    const std::string& at(std::size_t i) const { return edges_[i]; }
    std::uint64_t not_kept() const { return not_kept_; }

  private:
    std::size_t limit_;
    std::vector<std::string> edges_;
    std::uint64_t not_kept_ = 0;
};

class StreamHistory {
  public:
    explicit StreamHistory(std::size_t capacity) : frames_(capacity ? capacity : 1) {}

    void push(const std::string& frame) {
        frames_[next_ % frames_.size()] = frame;  // assignment keeps the slot's capacity
        ++next_;
    }
    std::uint64_t next() const { return next_; }  // the sequence number the next frame gets
    std::uint64_t first() const { return next_ > frames_.size() ? next_ - frames_.size() : 0; }
    std::size_t capacity() const { return frames_.size(); }
    const std::string& at(std::uint64_t seq) const { return frames_[seq % frames_.size()]; }

    // Where a client at `cursor` reads from now: the oldest kept if it was overwritten (a new client, cursor
    // 0, gets the whole history), the newest frame if a client past its history (`caught_up`) lags by more
    // than max_lag. `skipped` counts the frames it will never see.
    std::uint64_t resume(std::uint64_t cursor, bool caught_up, std::uint64_t max_lag, std::uint64_t& skipped) const {
        const std::uint64_t oldest = first();
        if (cursor < oldest) {
            if (caught_up) skipped += oldest - cursor;
            cursor = oldest;
        }
        if (caught_up && next_ > cursor + max_lag) {
            skipped += next_ - 1 - cursor;
            cursor = next_ - 1;
        }
        return cursor;
    }

  private:
    std::vector<std::string> frames_;
    std::uint64_t next_ = 0;
};

}  // namespace hilgate::web
