// `hilgate emulate testset`: an emulated stimulus instrument (an air data test set, a rate table) obeying a
// shipped profile's command set, on a raw TCP socket or a virtual serial bus, so the closed loop runs without
// hardware. The instrument itself is bridge/stimulus/instrument; this is its thin shell.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <iostream>

#include "bridge/cli/command.hpp"
#include "bridge/stimulus/instrument_server.hpp"
#include "drivers/serial/virtual_bus.hpp"

namespace hilgate::cli {

std::string emulate_testset_manual();

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

}  // namespace

int run_emulate_testset(int argc, char** argv) {
    CLI::App app{"emulated stimulus instrument", "hilgate emulate testset"};
    std::string tcp, pty, profile_name = "druck-adts405";
    stimulus::InstrumentSettings s;
    double duration_s = 0, speed = 1;
    bool quiet = false;
    app.add_option("--tcp", tcp);
    app.add_option("--pty", pty);
    app.add_option("--profile", profile_name);
    app.add_option("--speed", speed)->check(CLI::PositiveNumber);
    app.add_option("--duration", duration_s)->check(CLI::NonNegativeNumber);
    app.add_option("--noise", s.noise)->check(CLI::NonNegativeNumber);
    app.add_option("--seed", s.seed);
    app.add_option("--fault-at", s.fault_at_s)->check(CLI::NonNegativeNumber);
    app.add_option("--fault-for", s.fault_for_s)->check(CLI::NonNegativeNumber);
    app.add_flag("--no-response", s.no_response);
    app.add_option("--leak", s.leak);
    app.add_flag("--stuck", s.stuck);
    app.add_flag("--quiet", quiet);
    if (!parse(app, argc, argv, emulate_testset_manual())) return 0;
    if (tcp.empty() == pty.empty()) throw UsageError("give --tcp HOST:PORT or --pty LINK");
    if ((s.no_response || s.leak != 0 || s.stuck) && s.fault_at_s < 0) s.fault_at_s = 0;
    stimulus::Instrument instrument(stimulus::load_profile(profile_name), s);

    struct sigaction sa{};
    sa.sa_handler = on_signal;
    ::sigaction(SIGINT, &sa, nullptr);
    ::sigaction(SIGTERM, &sa, nullptr);
    std::signal(SIGPIPE, SIG_IGN);
    stimulus::InstrumentServer server(instrument, speed, [quiet](std::string_view line, const auto& reply) {
        if (!quiet) std::cerr << "<< " << line << (reply ? "\n>> " + *reply : "") << '\n';
    });
    std::unique_ptr<serial::VirtualSerialBus> bus;
    if (!pty.empty()) {
        auto created = serial::VirtualSerialBus::create(pty);
        if (!created) throw UsageError(created.error().message);
        bus = std::move(*created);
        server.serve_tty(bus->fd());
    } else {
        try {
            tcp = tcp.substr(0, tcp.rfind(':') + 1) + std::to_string(server.listen_tcp(tcp));
        } catch (const std::runtime_error& e) {
            throw UsageError(std::string("--tcp ") + e.what());
        }
    }
    std::cerr << "hilgate: emulated " << instrument.profile().name << " on " << (pty.empty() ? "tcp " + tcp : pty)
              << (s.fault_at_s >= 0 ? " (fault from t = " + std::to_string(s.fault_at_s) + " s)" : "") << std::endl;
    server.run(g_stop, duration_s);
    std::cerr << "hilgate: emulated " << instrument.profile().name << ": " << server.lines() << " lines\n";
    return 0;
}

std::string emulate_testset_manual() {
    return R"(hilgate emulate testset - an emulated stimulus instrument obeying a shipped profile

SYNOPSIS
  hilgate emulate testset (--tcp HOST:PORT | --pty LINK) [--profile NAME] [--speed X] [--duration S]
                          [--noise F] [--seed N] [--fault-at S] [--fault-for S] [--no-response] [--leak RATE]
                          [--stuck] [--quiet]

DESCRIPTION
  Plays the instrument a [[stimulus]] profile describes (default druck-adts405; also druck-pace,
  laversab-6300, acutrol-rate-table), so the closed loop runs without hardware:
  - *IDN?, *RST, *CLS, *OPC? and the profile's error query with an error queue: -113 "Undefined header"
    for junk, -104 for a bad number, -222 "Data out of range" for a set-point or rate beyond the profile's
    limits (not applied); the queue holds 10 entries;
  - each quantity is a slew-rate-limited controller (rate from the profile's rate command, a quarter of its
    max_rate by default) with a first-order settle (0.2 s) and no overshoot, in control mode only;
  - measured values carry Gaussian noise of F times the quantity's tolerance (default 0.05);
  - the status query sets each quantity's settled_mask after 0.5 s within its tolerance;
  - the safe-state sequence goes to ground (field pressure, zero speed and position).
  One TCP client at a time (a new connection replaces the old one); --pty creates a virtual serial bus.
  --speed runs the instrument's clock X times faster than the wall clock (for runs at [bench] speed X).

FAULTS (from --fault-at S, for --fault-for S; from the start when only the switch is given)
  --no-response   executes commands but never answers
  --leak RATE     the first quantity drifts by RATE device units per second in control mode
  --stuck         actual values stop moving

EXIT STATUS
  0 at --duration or on SIGINT / SIGTERM; 2 on bad options.
)";
}

}  // namespace hilgate::cli
