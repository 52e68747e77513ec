#pragma once
// One conversation with a stimulus device, in its profile's words: bring it up, command a quantity and verify
// (error queue, set-point read back), read the actual value, ask the status, put it in its safe state. Blocking
// with the profile's timeout; it runs on the device's worker thread, never on the frame path. The link is an
// interface so the unit tests drive a session with a scripted instrument.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <tl/expected.hpp>

#include "bridge/stimulus/profile.hpp"
#include "drivers/serial/byte_stream.hpp"

namespace hilgate::stimulus {

enum class ErrorKind : std::uint8_t {
    link,          // the connection failed or closed
    no_answer,     // no reply within the timeout
    garbage,       // a reply that is not what the query returns
    device_error,  // the error queue was not empty after a command (the device refused it)
    mismatch,      // the set-point or rate read back differs from what was sent
};
std::string_view to_string(ErrorKind k);

struct Error {
    ErrorKind kind;
    std::string message;
};

template <class T>
using Result = tl::expected<T, Error>;

// Lines of text to and from an instrument.
class LineLink {
  public:
    virtual ~LineLink() = default;
    virtual Result<void> send(std::string_view line) = 0;  // the terminator is added
    // The next line (CR, LF or CRLF ends it), or no_answer after `timeout`.
    virtual Result<std::string> receive(std::chrono::milliseconds timeout) = 0;
};

// A LineLink over a byte stream (a TCP socket or a serial port).
class StreamLink final : public LineLink {
  public:
    StreamLink(std::unique_ptr<serial::ByteStream> stream, Terminator terminator);
    Result<void> send(std::string_view line) override;
    Result<std::string> receive(std::chrono::milliseconds timeout) override;

  private:
    std::unique_ptr<serial::ByteStream> stream_;
    std::string_view terminator_;
    std::string pending_;  // bytes after the last full line
};

// What the session says and hears, for the record and the log (command, reply, error).
enum class TrafficKind : std::uint8_t { command, reply, error };
using TrafficLog = std::function<void(TrafficKind, std::string_view)>;

struct Measured {
    double value = 0;               // device units
    std::optional<bool> in_limits;  // the device's own at-set-point flag, when the measure reply carries one
};

class Session {
  public:
    Session(const Profile& profile, LineLink& link, TrafficLog log = {});

    // *IDN? (when the profile has it), *CLS-style init, each quantity's rate (verified), control mode.
    Result<std::string> start(const std::vector<double>& rates);  // rates in rate units per quantity (0: none)
    // The set-point rounded to the quantity's resolution, then (check) the error queue and the set-point read
    // back where the profile can.
    Result<void> command(std::size_t quantity, double value, bool check = true);
    Result<Measured> measure(std::size_t quantity);
    Result<std::uint32_t> status();
    // The safe-state sequence, then its confirmation query when the profile has one (true: confirmed).
    Result<bool> safe();

    const Profile& profile() const { return *profile_; }
    std::uint64_t commands() const { return commands_; }
    std::uint64_t queries() const { return queries_; }

  private:
    Result<void> send(std::string_view command);
    Result<std::string> query(std::string_view command);
    Result<double> query_number(std::string_view command);
    Result<void> check_errors(std::string_view after);
    Result<void> verify(std::string_view query_text, double expected, double resolution, std::string_view what);

    const Profile* profile_;
    LineLink* link_;
    TrafficLog log_;
    std::chrono::milliseconds timeout_;
    std::uint64_t commands_ = 0, queries_ = 0;
};

}  // namespace hilgate::stimulus
