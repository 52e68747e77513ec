#pragma once
// The one interface every bus adapter of the bridge implements (ARINC-429 converters, CAN, Modbus servers
// and clients): bindings resolved at start-up, file descriptors in the engine's one event loop, measurements
// to the engine, decisions back out, the sensors played on emulated buses, and named counters for the live
// status, the control socket and the record.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/channel.hpp"
#include "bridge/engine/event_loop.hpp"
#include "bridge/engine/observer.hpp"

namespace hilgate::engine {

// What a port calls while running: the engine.
class PortHost {
public:
    virtual double clock_s() const = 0;  // run (simulation) time now
    virtual double speed() const = 0;    // simulation seconds per wall second (a kernel timestamp's age scales)
    virtual void on_measurement(std::size_t parameter, const Measurement& m) = 0;
    virtual bool wants_frames() const = 0;  // someone records raw frames: fill a FrameRecord
    virtual void on_frame(const FrameRecord& f) = 0;
    virtual void on_event(std::string_view name) = 0;  // a named event (a GPIO edge): starts event-triggered faults

protected:
    ~PortHost() = default;
};

// Bus-level faults an emulated device applies to one parameter's frames.
struct WordFault {
    std::optional<unsigned> force_ssm;  // ARINC-429 SSM code to send instead of the normal one
    bool corrupt_parity = false;        // ARINC-429 parity; CAN: a wrong message code (lost frame)
    bool drop = false;
};

// The expected interval of an input stream (0: unknown), from the label database or the message schedule.
struct Intervals {
    double min_s = 0;
    double max_s = 0;
    bool emulate_every_tick = false;  // a polled device: its emulated register follows the model every tick
    bool wall_clock = false;          // a poll schedule: the engine scales the interval by the speed
};

struct NamedCounter {
    std::string_view name;
    std::uint64_t value;
};

class BusPort {
public:
    BusPort(const config::BusConfig& bus, std::uint16_t index) : bus_(&bus), index_(index) {}
    virtual ~BusPort() = default;
    BusPort(const BusPort&) = delete;
    BusPort& operator=(const BusPort&) = delete;

    const config::BusConfig& config() const { return *bus_; }
    std::uint16_t index() const { return index_; }  // into BridgeConfig::buses

    // Errors are ConfigError at the binding. A kind that cannot carry the direction says so.
    virtual Intervals bind_input(std::size_t parameter, const config::ParameterConfig& p, const config::Binding& b);
    virtual void bind_output(std::size_t parameter, const config::ParameterConfig& p, const config::Binding& b);
    virtual void start() {}  // after every binding (a server builds its map and listens, a poller starts)
    virtual void stop() {}   // the run is over: no more traffic of its own (the final counters hold)
    virtual void attach(EventLoop& loop, PortHost& host) = 0;
    virtual void publish(std::size_t parameter, const Decision& d, validate::Health health) = 0;
    // Writes what publish() / emulate() buffered during this turn of the event loop (one write per port).
    virtual void flush() {}
    // A fault of the campaign became active / inactive (GPIO outputs follow faults by name or target).
    virtual void on_fault(std::string_view /*name*/, std::string_view /*target*/, bool /*active*/) {}

    // Emulation: the port plays the sensors itself (a virtual converter, CAN node, Modbus device).
    bool emulated() const { return bus_->emulate; }
    virtual void emulate(std::size_t parameter, double t_s, double value_si, const WordFault& fault);
    // Emulated frames sent and not yet received back (in a kernel buffer): simulated time waits for them.
    virtual std::uint64_t in_flight() const { return 0; }

    virtual std::string describe() const = 0;  // "cobs on /tmp/hilgate/a429-in (virtual)"
    // Named counters; the first two are always what the bus received and what it sent (the status line sums
    // them), the rest what it dropped, refused or found malformed.
    virtual void counters(std::vector<NamedCounter>& out) const = 0;

protected:
    [[noreturn]] void unsupported(const config::Binding& b, std::string_view what) const;

private:
    const config::BusConfig* bus_;
    std::uint16_t index_;
};

}  // namespace hilgate::engine
