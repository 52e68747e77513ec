// Stimulus set-points per second with write-then-verify over a real TCP socket on loopback: the session's
// command (set-point, error queue, set-point read back) and measure, against the emulated ADTS 405
// (bridge/stimulus/instrument) served by a thread of this process, as `hilgate emulate testset` serves it.
#include <benchmark/benchmark.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <arpa/inet.h>
#include <atomic>
#include <thread>

#include "bridge/stimulus/instrument.hpp"
#include "bridge/stimulus/session.hpp"
#include "drivers/net/tcp_stream.hpp"

using namespace hilgate;

namespace {

// One client at a time, lines in, replies out: the emulator's loop without its CLI.
class InstrumentServer {
  public:
    InstrumentServer() : instrument_(stimulus::load_profile("druck-adts405"), {}) {
        listen_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        socklen_t len = sizeof a;
        ::bind(listen_, reinterpret_cast<sockaddr*>(&a), sizeof a);
        ::listen(listen_, 1);
        ::getsockname(listen_, reinterpret_cast<sockaddr*>(&a), &len);
        port_ = ntohs(a.sin_port);
        thread_ = std::thread([this] { serve(); });
    }
    ~InstrumentServer() {
        stop_ = true;
        thread_.join();
        ::close(listen_);
    }
    int port() const { return port_; }

  private:
    void serve() {
        int client = -1;
        std::string pending;
        double t = 0;
        while (!stop_) {
            pollfd fds[2] = {{listen_, POLLIN, 0}, {client, POLLIN, 0}};
            if (::poll(fds, 2, 20) <= 0) continue;
            if (fds[0].revents & POLLIN) client = ::accept4(listen_, nullptr, nullptr, SOCK_CLOEXEC);
            if (client < 0 || !(fds[1].revents & POLLIN)) continue;
            char buffer[4096];
            const ssize_t n = ::read(client, buffer, sizeof buffer);
            if (n <= 0) {
                ::close(client);
                client = -1;
                continue;
            }
            pending.append(buffer, static_cast<std::size_t>(n));
            for (std::size_t end; (end = pending.find('\n')) != std::string::npos;) {
                t += 1e-3;
                if (auto reply = instrument_.handle(pending.substr(0, end), t)) {
                    *reply += '\n';
                    [[maybe_unused]] auto w = ::write(client, reply->data(), reply->size());
                }
                pending.erase(0, end + 1);
            }
        }
        if (client >= 0) ::close(client);
    }
    stimulus::Instrument instrument_;
    int listen_ = -1, port_ = 0;
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

void BM_SetpointVerifiedTcp(benchmark::State& state) {
    InstrumentServer server;
    const auto profile = stimulus::load_profile("druck-adts405");
    auto stream = net::connect_tcp("127.0.0.1", server.port(), serial::Clock::now() + std::chrono::seconds(2));
    if (!stream) {
        state.SkipWithError(stream.error().message.c_str());
        return;
    }
    stimulus::StreamLink link(std::move(*stream), profile.terminator);
    stimulus::Session session(profile, link);
    if (!session.start({6000.0, 300.0})) {
        state.SkipWithError("start failed");
        return;
    }
    double altitude = 1000;
    for (auto _ : state) {
        altitude += 0.5;
        if (!session.command(0, altitude) || !session.measure(0)) {
            state.SkipWithError("a set-point failed");
            return;
        }
    }
    state.SetItemsProcessed(state.iterations());  // set-points, each written, verified and read back
    state.counters["lines_per_setpoint"] =
        static_cast<double>(session.commands()) / static_cast<double>(state.iterations() + 1);
}
BENCHMARK(BM_SetpointVerifiedTcp)->UseRealTime()->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
