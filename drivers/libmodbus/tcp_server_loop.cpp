#include "drivers/libmodbus/tcp_server_loop.hpp"

#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <modbus/modbus.h>
#include <algorithm>
#include <cerrno>

#include "drivers/libmodbus/server.hpp"
#include "drivers/sched/placement.hpp"

namespace hilgate::modbus {

namespace {
constexpr std::uint64_t kListenTag = 0, kStopTag = 1;
}

TcpServerLoop::TcpServerLoop(ModbusServer& server, int listen_fd, int stop_fd, int max_clients)
    : server_(server),
      listen_fd_(listen_fd),
      stop_fd_(stop_fd),
      epoll_fd_(epoll_create1(EPOLL_CLOEXEC)),
      max_clients_(max_clients) {
    epoll_event ev{EPOLLIN, {.u64 = kListenTag}};
    epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &ev);
    ev.data.u64 = kStopTag;
    epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, stop_fd_, &ev);
}

TcpServerLoop::~TcpServerLoop() {
    for (auto& c : clients_)
        if (c->fd >= 0) ::close(c->fd);
    ::close(epoll_fd_);
}

void TcpServerLoop::run() {
    std::array<epoll_event, 64> events{};
    for (;;) {
        const int n =
            epoll_wait(epoll_fd_, events.data(), static_cast<int>(events.size()), next_timeout_ms());
        if (n < 0 && errno != EINTR) return;
        for (int i = 0; i < n; ++i) {
            const std::uint64_t tag = events[static_cast<std::size_t>(i)].data.u64;
            if (tag == kStopTag) return;
            if (tag == kListenTag) {
                accept_clients();
                continue;
            }
            Client* c = reinterpret_cast<Client*>(tag);
            const std::uint32_t what = events[static_cast<std::size_t>(i)].events;
            if (what & (EPOLLERR | EPOLLHUP)) {
                close_client(*c);
                continue;
            }
            if (what & EPOLLOUT) {
                if (flush(*c)) pump(*c);
            }
            if (c->fd >= 0 && (what & EPOLLIN)) on_readable(*c);
        }
        fire_due();
        std::erase_if(clients_, [](const auto& c) { return c->fd < 0; });
    }
}

void TcpServerLoop::accept_clients() {
    for (;;) {
        const int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0) return;
        if (static_cast<int>(clients_.size()) >= max_clients_) {
            ::close(fd);
            const std::lock_guard lock(server_.mutex_);
            ++server_.counters_.clients_rejected;
            continue;
        }
        const int one = 1;
        setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        auto client = std::make_unique<Client>();
        client->fd = fd;
        epoll_event ev{EPOLLIN, {.ptr = client.get()}};
        epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev);
        clients_.push_back(std::move(client));
        const std::lock_guard lock(server_.mutex_);
        ++server_.counters_.clients_accepted;
        server_.counters_.clients_now = clients_.size();
    }
}

void TcpServerLoop::on_readable(Client& c) {
    if (c.delayed || c.out_len > 0) return;  // keep request order: nothing new until the pending reply is out
    auto space = c.framer.space();
    const ssize_t got = recv(c.fd, space.data(), space.size(), 0);
    if (got == 0 || (got < 0 && errno != EAGAIN && errno != EINTR)) {
        close_client(c);
        return;
    }
    if (got > 0) c.framer.commit(static_cast<std::size_t>(got));
    pump(c);
}

void TcpServerLoop::pump(Client& c) {
    PduBuffer pdu{};
    while (c.fd >= 0 && !c.delayed && c.out_len == 0) {
        std::optional<FrameError> error;
        const auto request = c.framer.next(error);
        if (error) {
            const std::lock_guard lock(server_.mutex_);
            ++server_.counters_.bad_frames;
        }
        if (error || (!request && c.framer.space().empty())) {
            close_client(c);
            return;
        }
        if (!request) break;
        const auto served = server_.serve(request->pdu, pdu);
        if (served.reply.length == 0) continue;
        c.out_len = tcp_response(request->transaction, request->unit,
                                 std::span(pdu).first(served.reply.length), c.out);
        c.out_sent = 0;
        if (served.delay_ms) {
            c.delayed = true;
            c.due = Clock::now() + std::chrono::milliseconds(served.delay_ms);
            arm(c, false, false);
            return;
        }
        if (!flush(c)) return;
    }
    if (c.fd >= 0) arm(c, true, false);
}

bool TcpServerLoop::flush(Client& c) {
    while (c.out_sent < c.out_len) {
        const ssize_t n = send(c.fd, c.out.data() + c.out_sent, c.out_len - c.out_sent, MSG_NOSIGNAL);
        if (n < 0 && errno == EAGAIN) {
            arm(c, false, true);
            return false;
        }
        if (n < 0) {
            close_client(c);
            return false;
        }
        c.out_sent += static_cast<std::size_t>(n);
    }
    c.out_len = c.out_sent = 0;
    return true;
}

void TcpServerLoop::close_client(Client& c) {
    if (c.fd < 0) return;
    epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c.fd, nullptr);
    ::close(c.fd);
    c.fd = -1;
    const std::lock_guard lock(server_.mutex_);
    server_.counters_.clients_now = server_.counters_.clients_now ? server_.counters_.clients_now - 1 : 0;
}

void TcpServerLoop::arm(Client& c, bool want_read, bool want_write) {
    epoll_event ev{(want_read ? EPOLLIN : 0u) | (want_write ? EPOLLOUT : 0u), {.ptr = &c}};
    epoll_ctl(epoll_fd_, EPOLL_CTL_MOD, c.fd, &ev);
}

int TcpServerLoop::next_timeout_ms() const {
    int timeout = -1;
    const auto now = Clock::now();
    for (const auto& c : clients_) {
        if (!c->delayed) continue;
        const auto ms = std::chrono::ceil<std::chrono::milliseconds>(c->due - now).count();
        const int wait = static_cast<int>(std::max<long long>(ms, 0));
        timeout = timeout < 0 ? wait : std::min(timeout, wait);
    }
    return timeout;
}

void TcpServerLoop::fire_due() {
    const auto now = Clock::now();
    for (auto& c : clients_) {
        if (c->fd < 0 || !c->delayed || c->due > now) continue;
        c->delayed = false;
        if (flush(*c)) pump(*c);
    }
}

tl::expected<void, std::string> ModbusServer::start_tcp(const TcpServerSettings& settings) {
    tcp_ctx_ = modbus_new_tcp(settings.bind.c_str(), settings.port);
    if (!tcp_ctx_) return tl::unexpected("tcp:" + settings.bind + ": " + modbus_strerror(errno));
    const int fd = modbus_tcp_listen(tcp_ctx_, 16);
    if (fd < 0)
        return tl::unexpected("tcp:" + settings.bind + ":" + std::to_string(settings.port) + ": " +
                              modbus_strerror(errno));
    // libmodbus owns the listening socket (modbus_close closes it); we only make accept() non-blocking.
    modbus_set_socket(tcp_ctx_, fd);
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    sockaddr_in addr{};
    socklen_t len = sizeof addr;
    getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
    tcp_port_ = ntohs(addr.sin_port);
    tcp_ = std::make_unique<TcpServerLoop>(*this, fd, stop_fd_, settings.max_clients);
    tcp_thread_ = std::thread([this] {
        sched::enter_worker_thread("hg-modbus-tcp");
        tcp_->run();
    });
    return {};
}

}  // namespace hilgate::modbus
