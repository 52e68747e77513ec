#pragma once
// The serial transport seen by the rest of hilgate: a non-blocking byte stream with a file descriptor for the
// event loop (epoll), plus blocking helpers with a deadline for tools. Backends: libserialport (real ports),
// termios (ptys and ports libserialport refuses), the virtual bus (a pty hilgate creates), and a reconnecting
// wrapper for hot-unplug.
#include <chrono>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <tl/expected.hpp>

namespace hilgate::serial {

enum class Parity : unsigned char { none, odd, even };
enum class FlowControl : unsigned char { none, rts_cts, xon_xoff };

struct SerialSettings {
    int baud = 115200;
    int data_bits = 8;  // 5..8
    Parity parity = Parity::none;
    int stop_bits = 1;  // 1 or 2
    FlowControl flow_control = FlowControl::none;
};

enum class IoErrorKind : unsigned char {
    not_found,     // no such device
    permission,    // not allowed to open it (group dialout?)
    busy,          // another process holds it
    unsupported,   // a setting the port cannot do (baud, parity)
    disconnected,  // the device went away or the peer hung up; reopen may help
    io,            // anything else
};

struct IoError {
    IoErrorKind kind = IoErrorKind::io;
    int sys_errno = 0;
    std::string message;  // "/dev/ttyUSB0: open: Permission denied"
};
std::string_view to_string(IoErrorKind kind);
IoError error_from_errno(std::string_view what, int err);  // maps errno to a kind

using Clock = std::chrono::steady_clock;

class ByteStream {
  public:
    virtual ~ByteStream() = default;
    virtual int fd() const = 0;  // non-blocking; -1 while there is no device (reconnecting)
    // Whatever is available now; 0 = nothing now (never blocks).
    virtual tl::expected<std::size_t, IoError> read(std::span<std::byte> out) = 0;
    // As much as fits now; 0 = the kernel buffer is full.
    virtual tl::expected<std::size_t, IoError> write(std::span<const std::byte> in) = 0;
    virtual std::string_view path() const = 0;

    // Waits (poll) until something can be read or the deadline passes; 0 = deadline passed with no data.
    tl::expected<std::size_t, IoError> read_for(std::span<std::byte> out, Clock::time_point deadline);
    // Writes everything, waiting for room until the deadline; returns the bytes written (short at the
    // deadline).
    tl::expected<std::size_t, IoError> write_all(std::span<const std::byte> in, Clock::time_point deadline);
};

// Parses "115200", "8N1", ... helpers for command lines: "none|odd|even", "none|rtscts|xonxoff".
tl::expected<SerialSettings, std::string> parse_settings(int baud, std::string_view frame,
                                                         std::string_view flow);

}  // namespace hilgate::serial
