#pragma once
// The GPIO transport interface: chips, lines, requests, values and edge events. The libgpiod v1 backend
// (drivers/gpiod/libgpiod_v1.hpp) and the in-process fake (bridge/gpio/fake_gpio.hpp) implement it, so a
// libgpiod v2 backend can be added without touching the bridge.
//
// Time: edge timestamps are the kernel's, in nanoseconds of CLOCK_MONOTONIC (the GPIO chardev uAPI uses
// CLOCK_MONOTONIC for line events since Linux 5.7; older kernels stamp CLOCK_REALTIME).
// Values are logical: with active_low set, 1 means "active" (electrically low).
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <tl/expected.hpp>
#include <vector>

namespace hilgate::gpio {

using Timestamp = std::chrono::nanoseconds;  // CLOCK_MONOTONIC since boot

enum class Edge : std::uint8_t { none, rising, falling, both };
enum class Bias : std::uint8_t { as_is, disable, pull_up, pull_down };
enum class Drive : std::uint8_t { push_pull, open_drain, open_source };

struct InputSettings {
    Edge edge = Edge::both;  // none: value reads only, no event fd
    Bias bias = Bias::as_is;
    bool active_low = false;
};

struct OutputSettings {
    int initial_value = 0;  // logical
    bool active_low = false;
    Drive drive = Drive::push_pull;
    Bias bias = Bias::as_is;
};

enum class Direction : std::uint8_t { input, output };

struct LineInfo {
    unsigned offset = 0;
    std::string name;      // empty when the line has no name
    std::string consumer;  // empty when the line is free
    bool used = false;     // requested by someone (or reserved by the kernel)
    Direction direction = Direction::input;
    bool active_low = false;
    Bias bias = Bias::as_is;
};

struct ChipInfo {
    std::string name;   // gpiochipN
    std::string label;  // driver's label, e.g. "pinctrl-bcm2711"
    std::string path;   // /dev/gpiochipN
    unsigned num_lines = 0;
};

// One edge as the kernel saw it (rising/falling are logical, after active-low).
struct EdgeEvent {
    Edge edge = Edge::rising;
    Timestamp timestamp{};
};

enum class GpioErrc : std::uint8_t {
    no_chips,           // no /dev/gpiochip* at all
    chip_not_found,     // chips exist, none matches
    not_a_chip,         // the path exists but is not a GPIO character device
    permission_denied,  // EACCES/EPERM on open or request
    line_not_found,
    line_busy,  // EBUSY: another consumer holds it
    not_supported,
    invalid_argument,
    io,
};

struct GpioError {
    GpioErrc code = GpioErrc::io;
    int os_errno = 0;
    std::string message;  // one line, names the chip/line
};

template <typename T>
using Result = tl::expected<T, GpioError>;

// A requested line. Destroying it releases the line.
class GpioLine {
  public:
    virtual ~GpioLine() = default;
    virtual unsigned offset() const = 0;
    virtual Result<int> get_value() = 0;
    virtual Result<void> set_value(int value) = 0;  // outputs only
    // Readable when events are pending; -1 when the line was requested without edge detection.
    virtual int event_fd() const = 0;
    // Non-blocking: copies pending events into `out`, returns how many (0 when none are pending).
    virtual Result<std::size_t> read_events(std::span<EdgeEvent> out) = 0;
};

class GpioChip {
  public:
    virtual ~GpioChip() = default;
    virtual const ChipInfo& info() const = 0;
    virtual Result<LineInfo> line_info(unsigned offset) = 0;
    // `line` is a line name or, when it is all digits, an offset.
    virtual Result<unsigned> find_line(std::string_view line) = 0;
    virtual Result<std::unique_ptr<GpioLine>> request_input(unsigned offset, const InputSettings& settings,
                                                            std::string_view consumer) = 0;
    virtual Result<std::unique_ptr<GpioLine>> request_output(unsigned offset, const OutputSettings& settings,
                                                             std::string_view consumer) = 0;
};

class GpioBackend {
  public:
    virtual ~GpioBackend() = default;
    // Every chip, in number order; error no_chips when none exists.
    virtual Result<std::vector<ChipInfo>> list_chips() = 0;
    // `chip` is a path (/dev/gpiochip0), a name (gpiochip0), a number (0) or a label.
    virtual Result<std::unique_ptr<GpioChip>> open_chip(std::string_view chip) = 0;
};

std::string_view to_string(Edge edge);
std::string_view to_string(Bias bias);
std::string_view to_string(GpioErrc code);

}  // namespace hilgate::gpio
