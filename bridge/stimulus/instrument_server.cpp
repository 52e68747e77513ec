#include "bridge/stimulus/instrument_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "bridge/engine/event_loop.hpp"

namespace hilgate::stimulus {

namespace {
double mono_s() { return static_cast<double>(engine::monotonic_ns()) * 1e-9; }
}  // namespace

InstrumentServer::InstrumentServer(Instrument& instrument, double speed, LineObserver observer)
    : instrument_(&instrument), speed_(speed), observer_(std::move(observer)), start_s_(mono_s()) {}

InstrumentServer::~InstrumentServer() {
    if (listen_ >= 0) ::close(listen_);
}

double InstrumentServer::now() const { return (mono_s() - start_s_) * speed_; }

int InstrumentServer::listen_tcp(const std::string& endpoint) {
    const auto colon = endpoint.rfind(':');
    if (colon == std::string::npos) throw std::runtime_error("'" + endpoint + "' is not HOST:PORT");
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    try {
        addr.sin_port = htons(static_cast<std::uint16_t>(std::stoi(endpoint.substr(colon + 1))));
    } catch (const std::exception&) {
        throw std::runtime_error("'" + endpoint + "' is not HOST:PORT");
    }
    if (::inet_pton(AF_INET, endpoint.substr(0, colon).c_str(), &addr.sin_addr) != 1)
        throw std::runtime_error("'" + endpoint.substr(0, colon) + "' is not an IPv4 address");
    listen_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(listen_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    socklen_t len = sizeof addr;
    if (::bind(listen_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listen_, 4) != 0 ||
        ::getsockname(listen_, reinterpret_cast<sockaddr*>(&addr), &len) != 0)
        throw std::runtime_error(endpoint + ": " + std::strerror(errno));
    return ntohs(addr.sin_port);
}

bool InstrumentServer::on_bytes(int fd, std::string_view bytes) {
    pending_ += bytes;
    for (std::size_t end; (end = pending_.find_first_of("\r\n")) != std::string::npos;) {
        const std::string line = pending_.substr(0, end);
        pending_.erase(0, end + 1);
        if (line.empty()) continue;
        lines_.fetch_add(1);
        const auto reply = instrument_->handle(line, now());
        if (observer_) observer_(line, reply);
        if (!reply) continue;
        const std::string out = *reply + std::string(terminator_text(instrument_->profile().terminator));
        if (::write(fd, out.data(), out.size()) != static_cast<ssize_t>(out.size())) return false;
    }
    if (pending_.size() > 65536) pending_.clear();  // junk without a terminator: dropped
    return true;
}

void InstrumentServer::run(const std::atomic<bool>& stop, double duration_s) {
    int client = tty_;
    while (!stop && (duration_s <= 0 || now() < duration_s)) {
        pollfd fds[2] = {{client, POLLIN, 0}, {listen_, POLLIN, 0}};
        const int n = ::poll(fds, 2, 10);
        instrument_->step(now());
        if (n <= 0) continue;
        if (fds[1].revents & POLLIN) {
            const int accepted = ::accept4(listen_, nullptr, nullptr, SOCK_CLOEXEC);
            if (accepted >= 0) {
                if (client >= 0) ::close(client);  // the newest client wins: a driver that reconnects
                client = accepted;
                pending_.clear();
            }
        }
        if (client < 0 || !(fds[0].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        char buffer[4096];
        const ssize_t got = ::read(client, buffer, sizeof buffer);
        if (got > 0 && on_bytes(client, std::string_view(buffer, static_cast<std::size_t>(got)))) continue;
        if (got < 0 && (errno == EAGAIN || errno == EINTR)) continue;
        if (client == tty_) {
            ::usleep(10'000);  // a tty with nobody on the other side: wait, do not spin
        } else {  // a TCP peer that left or could not be answered
            ::close(client);
            client = -1;
        }
    }
    if (client >= 0 && client != tty_) ::close(client);
}

BackgroundInstrument::BackgroundInstrument(const std::string& profile, InstrumentSettings settings)
    : instrument_(load_profile(profile), settings),
      server_(instrument_, 1.0,
              [this](std::string_view line, const std::optional<std::string>&) {
                  const std::lock_guard lock(mutex_);
                  lines_.emplace_back(line);
              }),
      port_(server_.listen_tcp("127.0.0.1:0")),
      thread_([this] { server_.run(stop_); }) {}

BackgroundInstrument::~BackgroundInstrument() {
    stop_ = true;
    thread_.join();
}

std::vector<std::string> BackgroundInstrument::lines() const {
    const std::lock_guard lock(mutex_);
    return lines_;
}

}  // namespace hilgate::stimulus
