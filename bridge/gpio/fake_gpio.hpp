#pragma once
// An in-process GPIO backend for tests and `hilgate demo`: chips and lines declared by the test, inputs
// driven by the test (electrical levels with timestamps), outputs recorded. It behaves like the kernel where
// the logic depends on it: active-low inverts, only requested edges are queued (16 per line, further ones
// dropped as the v1 uAPI does), a line can be held by one request at a time, and each edge-requested
// line has a real non-blocking eventfd so an epoll loop can wait on it.
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "drivers/gpiod/gpio_backend.hpp"

namespace hilgate::gpio {

struct FakeLineState {
    std::string name;
    std::string consumer;  // set while requested (or by hold_by_other)
    bool requested = false;
    Direction direction = Direction::input;
    bool active_low = false;
    Bias bias = Bias::as_is;
    Edge edge = Edge::none;
    int physical = 0;          // electrical level on the pin
    std::vector<int> written;  // physical levels driven by outputs, in order
    std::deque<EdgeEvent> queue;
    std::uint64_t dropped = 0;  // edges lost to a full queue
    int event_fd = -1;
};

struct FakeChipState {
    ChipInfo info;
    std::vector<FakeLineState> lines;
};

class FakeGpioBackend final : public GpioBackend {
  public:
    static constexpr std::size_t kQueueDepth = 16;  // the kernel's v1 line-event kfifo

    FakeGpioBackend();
    // `line_names` gives the line count; an empty name is an unnamed line.
    void add_chip(std::string name, std::string label, std::vector<std::string> line_names);
    // The electrical level of an input pin changes at time t (queues an event if the line asked for it).
    void drive(std::string_view chip, unsigned offset, int physical_level, Timestamp t);
    // Marks a line as used by another program, so requesting it fails with line_busy.
    void hold_by_other(std::string_view chip, unsigned offset, std::string consumer);
    FakeLineState& line(std::string_view chip, unsigned offset);

    Result<std::vector<ChipInfo>> list_chips() override;
    Result<std::unique_ptr<GpioChip>> open_chip(std::string_view chip) override;

  private:
    std::shared_ptr<std::vector<FakeChipState>> chips_;
};

}  // namespace hilgate::gpio
