// `hilgate emulate testset`: an emulated stimulus instrument (an air data test set, a rate table) obeying a
// shipped profile's command set, on a raw TCP socket or a virtual serial bus, so the closed loop runs without
// hardware. The instrument itself is bridge/stimulus/instrument; this is its thin shell.
#include <CLI/CLI.hpp>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <arpa/inet.h>
#include <atomic>
#include <csignal>
#include <cstring>
#include <iostream>

#include "bridge/cli/command.hpp"
#include "bridge/stimulus/instrument.hpp"
#include "drivers/serial/virtual_bus.hpp"

namespace hilgate::cli {

std::string emulate_testset_manual();

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

double now_s() {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// Lines in (CR, LF or CRLF), replies out with the profile's terminator, on one fd.
class Conversation {
  public:
    Conversation(stimulus::Instrument& instrument, double speed, double start, bool quiet)
        : instrument_(&instrument), speed_(speed), start_(start), quiet_(quiet) {}
    // Bytes received; false when the reply could not be written (the peer went away).
    bool on_bytes(int fd, std::string_view bytes) {
        pending_ += bytes;
        std::size_t end;
        while ((end = pending_.find_first_of("\r\n")) != std::string::npos) {
            const std::string line = pending_.substr(0, end);
            pending_.erase(0, end + 1);
            if (line.empty()) continue;
            ++lines_;
            const auto reply = instrument_->handle(line, (now_s() - start_) * speed_);
            if (!quiet_) std::cerr << "<< " << line << (reply ? "\n>> " + *reply : "") << '\n';
            if (!reply) continue;
            const std::string out = *reply + std::string(stimulus::terminator_text(instrument_->profile().terminator));
            if (::write(fd, out.data(), out.size()) != static_cast<ssize_t>(out.size())) return false;
        }
        if (pending_.size() > 65536) pending_.clear();  // junk without a terminator: drop it
        return true;
    }
    void step() { instrument_->step((now_s() - start_) * speed_); }
    std::uint64_t lines() const { return lines_; }

  private:
    stimulus::Instrument* instrument_;
    double speed_, start_;
    bool quiet_;
    std::string pending_;
    std::uint64_t lines_ = 0;
};

int listen_tcp(const std::string& endpoint) {
    const auto colon = endpoint.rfind(':');
    if (colon == std::string::npos) throw UsageError("--tcp is HOST:PORT");
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(std::stoi(endpoint.substr(colon + 1))));
    if (::inet_pton(AF_INET, endpoint.substr(0, colon).c_str(), &addr.sin_addr) != 1)
        throw UsageError("--tcp: '" + endpoint.substr(0, colon) + "' is not an IPv4 address");
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 4) != 0)
        throw UsageError("--tcp " + endpoint + ": " + std::strerror(errno));
    return fd;
}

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
    const double start = now_s();
    Conversation conversation(instrument, speed, start, quiet);
    std::unique_ptr<serial::VirtualSerialBus> bus;
    int listen_fd = -1, client = -1;
    if (!pty.empty()) {
        auto created = serial::VirtualSerialBus::create(pty);
        if (!created) throw UsageError(created.error().message);
        bus = std::move(*created);
        client = bus->fd();
    } else {
        listen_fd = listen_tcp(tcp);
    }
    std::cerr << "hilgate: emulated " << instrument.profile().name << " on " << (pty.empty() ? "tcp " + tcp : pty)
              << (s.fault_at_s >= 0 ? " (fault from t = " + std::to_string(s.fault_at_s) + " s)" : "") << '\n';
    while (!g_stop && (duration_s <= 0 || (now_s() - start) * speed < duration_s)) {
        pollfd fds[2] = {{client, POLLIN, 0}, {listen_fd, POLLIN, 0}};
        const int n = ::poll(fds, 2, 10);
        conversation.step();
        if (n <= 0) continue;
        if (fds[1].revents & POLLIN) {
            const int accepted = ::accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC);
            if (client >= 0 && accepted >= 0) ::close(client);  // the newest client wins (a reconnect)
            if (accepted >= 0) client = accepted;
        }
        if (client >= 0 && (fds[0].revents & (POLLIN | POLLHUP | POLLERR))) {
            char buffer[1024];
            const ssize_t got = ::read(client, buffer, sizeof buffer);
            const bool gone = got == 0 || (got < 0 && errno != EAGAIN && errno != EINTR);
            if (got > 0 && conversation.on_bytes(client, std::string_view(buffer, static_cast<std::size_t>(got))))
                continue;
            if ((gone || got > 0) && !bus) {
                ::close(client);
                client = -1;
            }
        }
    }
    if (client >= 0 && !bus) ::close(client);
    if (listen_fd >= 0) ::close(listen_fd);
    std::cerr << "hilgate: emulated " << instrument.profile().name << ": " << conversation.lines() << " lines\n";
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
