// `hilgate emulate a429`: an emulated serial ARINC-429 converter transmitting a schedule of labels, like a
// bus analyser's transmit list, on a real port or on a virtual bus (pty) it creates.
#include <fmt/format.h>
#include <time.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <iostream>
#include <vector>

#include "bridge/a429/schedule.hpp"
#include "bridge/a429/tool_support.hpp"
#include "bridge/cli/command.hpp"
#include "drivers/serial/open.hpp"
#include "drivers/serial/virtual_bus.hpp"

namespace hilgate::cli {

std::string emulate_a429_manual() {
    return R"(hilgate emulate a429 - an emulated serial ARINC-429 converter

SYNOPSIS
  hilgate emulate a429 (--port PATH | --pty LINK) --framing F --schedule FILE [--labels FILE]
                       [--label-order wire|readable] [--byte-order le|be] [--duration S]
                       [--baud N] [--format 8N1] [--flow none|rtscts|xonxoff] [--backend auto|libserialport|termios]

DESCRIPTION
  Transmits the words of a schedule (TOML, see examples/a429-schedule.toml) framed the way a serial
  ARINC-429 converter frames received words, so a monitor, the gateway or the system under test can read it
  as if a converter were plugged in. Each [[word]] gives a label (and equipment), SDI, SSM, channel, a rate
  and a value source: constant, ramp (sawtooth from -> to over period_s) or sine (offset, amplitude,
  period_s, phase_deg). Values are encoded through the label database; a value the label cannot carry is a
  configuration error. bad_parity_every = N flips the parity of every Nth word (fault injection).
  Model-output sources (the sensor models driving the emulator) come with the bridge (`hilgate run`); they
  are not available in this command yet, and a schedule asking for source = "model" is rejected.
  Timestamps in the frames (cobs, ascii) are the due times in µs since start.
  --pty LINK creates a pty pair and publishes its slave as the symlink LINK (removed on exit); --port PATH
  writes to an existing port (a real converter's link, or one end of a socat pty pair).
  If nobody reads a virtual bus, frames that no longer fit are dropped and counted, never half-written.

OPTIONS
  --port PATH         transmit on this serial port (termios for ptys, libserialport otherwise)
  --pty LINK          create a virtual bus and publish it as LINK
  --framing F         cobs | sync7 | ascii | raw-le | raw-be
  --schedule FILE     the transmit list (TOML)
  --labels FILE       label database (default: the built-in one)
  --label-order O     label byte as the converter presents it: wire (default) | readable
  --byte-order B      byte order of the word in cobs records: le (default) | be
  --duration S        stop after S seconds (default: until SIGINT/SIGTERM)
  --baud N, --format F, --flow F, --backend B   serial settings of a real port (default 921600 8N1, none)

EXAMPLES
  hilgate emulate a429 --pty /tmp/adc429 --framing cobs --schedule examples/a429-schedule.toml
  hilgate emulate a429 --port /dev/ttyUSB0 --baud 2000000 --framing cobs --schedule adc.toml --duration 60

EXIT CODES
  0 done, 2 bad options, schedule or port
)";
}

namespace {

struct Transmitter {
    serial::ByteStream& port;
    a429::Framer& framer;
    std::vector<std::byte> pending;  // whole frames not yet accepted by the kernel
    std::uint64_t frames = 0, dropped = 0, unencodable = 0;
    static constexpr std::size_t kMaxPending = 64 * 1024;

    void queue(const a429::ReceivedWord& w) {
        std::array<std::byte, 32> frame{};
        const std::size_t n = framer.encode(w, frame);
        if (n == 0) {
            ++unencodable;  // e.g. channel 2 on a framing with one channel bit
            return;
        }
        if (pending.size() + n > kMaxPending) {
            ++dropped;
            return;
        }
        pending.insert(pending.end(), frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(n));
        ++frames;
    }
    void flush() {
        if (pending.empty()) return;
        auto n = port.write(pending);
        if (!n) throw UsageError(n.error().message);
        pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(*n));
    }
};

void sleep_until(serial::Clock::time_point t) {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
    const timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
    ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
}

}  // namespace

int run_emulate_a429(int argc, char** argv) {
    CLI::App app{"emulated serial ARINC-429 converter", "hilgate emulate a429"};
    a429::PortOptions port_options;
    port_options.add_to(app);
    std::string port_path, pty_link, schedule_file, labels_file;
    double duration_s = 0;
    auto* port_opt = app.add_option("--port", port_path);
    app.add_option("--pty", pty_link)->excludes(port_opt);
    app.add_option("--schedule", schedule_file)->required();
    app.add_option("--labels", labels_file);
    app.add_option("--duration", duration_s);
    if (!parse(app, argc, argv, emulate_a429_manual())) return 0;
    if (port_path.empty() == pty_link.empty()) throw UsageError("give one of --port PATH or --pty LINK");
    if (duration_s < 0) throw UsageError("--duration must be >= 0");

    auto framer = port_options.make();
    const auto settings = port_options.settings();
    a429::LabelDb db = a429::LabelDb::builtin();
    if (!labels_file.empty()) {
        auto loaded = a429::LabelDb::load(labels_file);
        if (!loaded) throw UsageError(loaded.error().what());
        db = std::move(*loaded);
    }
    auto schedule = a429::load_schedule(schedule_file, db);
    if (!schedule) throw UsageError(schedule.error());

    std::unique_ptr<serial::ByteStream> port;
    if (!pty_link.empty()) {
        auto bus = serial::VirtualSerialBus::create(pty_link, settings);
        if (!bus) throw UsageError(bus.error().message);
        std::cerr << "hilgate: virtual bus " << pty_link << " -> " << (*bus)->slave_path() << '\n';
        port = std::move(*bus);
    } else {
        auto opened = serial::open_serial(port_path, settings, port_options.backend_kind());
        if (!opened) throw UsageError(opened.error().message);
        port = std::move(*opened);
    }

    a429::install_stop_signals();
    a429::ScheduleRunner runner(*schedule);
    Transmitter tx{*port, *framer, {}};
    tx.pending.reserve(Transmitter::kMaxPending);
    const auto start = serial::Clock::now();
    for (;;) {
        const double now_s = std::chrono::duration<double>(serial::Clock::now() - start).count();
        if (a429::stop_requested() || (duration_s > 0 && now_s >= duration_s)) break;
        runner.run_until(now_s, [&](const a429::ReceivedWord& w) { tx.queue(w); });
        tx.flush();
        double next_s = std::min(runner.next_due_s(), now_s + 0.1);  // wake at least every 100 ms for signals
        if (duration_s > 0) next_s = std::min(next_s, duration_s);
        if (!tx.pending.empty()) next_s = std::min(next_s, now_s + 0.001);
        sleep_until(start + std::chrono::duration_cast<serial::Clock::duration>(
                                std::chrono::duration<double>(next_s)));
    }
    tx.flush();
    const auto& c = runner.counters();
    std::cerr << fmt::format(
        "hilgate: emulate a429: {} words scheduled, {} frames queued, {} dropped (no room), "
        "{} not representable in {}, {} encode errors, {} with bad parity on purpose\n",
        c.words, tx.frames, tx.dropped, tx.unencodable, framer->name(), c.encode_errors, c.bad_parity);
    return 0;
}

}  // namespace hilgate::cli
