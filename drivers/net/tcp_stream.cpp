#include "drivers/net/tcp_stream.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <cerrno>
#include <cstring>

namespace hilgate::net {

namespace {

using serial::IoError;
using serial::IoErrorKind;

class TcpStream final : public serial::ByteStream {
  public:
    TcpStream(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}
    ~TcpStream() override { ::close(fd_); }
    int fd() const override { return fd_; }
    std::string_view path() const override { return name_; }

    tl::expected<std::size_t, IoError> read(std::span<std::byte> out) override {
        const ssize_t n = ::recv(fd_, out.data(), out.size(), 0);
        if (n > 0) return static_cast<std::size_t>(n);
        if (n == 0) return tl::unexpected(IoError{IoErrorKind::disconnected, 0, name_ + ": the peer closed"});
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return std::size_t{0};
        return tl::unexpected(serial::error_from_errno(name_ + ": recv", errno));
    }
    tl::expected<std::size_t, IoError> write(std::span<const std::byte> in) override {
        const ssize_t n = ::send(fd_, in.data(), in.size(), MSG_NOSIGNAL);
        if (n >= 0) return static_cast<std::size_t>(n);
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return std::size_t{0};
        const int err = errno;
        if (err == EPIPE || err == ECONNRESET)
            return tl::unexpected(IoError{IoErrorKind::disconnected, err, name_ + ": send: " + std::strerror(err)});
        return tl::unexpected(serial::error_from_errno(name_ + ": send", err));
    }

  private:
    int fd_;
    std::string name_;
};

}  // namespace

tl::expected<std::unique_ptr<serial::ByteStream>, serial::IoError> connect_tcp(const std::string& host, int port,
                                                                               serial::Clock::time_point deadline) {
    const std::string name = host + ":" + std::to_string(port);
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* found = nullptr;
    if (const int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found); rc != 0)
        return tl::unexpected(IoError{IoErrorKind::not_found, 0, name + ": " + ::gai_strerror(rc)});
    IoError last{IoErrorKind::disconnected, 0, name + ": no address"};
    for (addrinfo* a = found; a; a = a->ai_next) {
        const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
        if (fd < 0) continue;
        int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
        if (rc < 0 && errno == EINPROGRESS) {
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - serial::Clock::now());
            pollfd p{fd, POLLOUT, 0};
            rc = ::poll(&p, 1, static_cast<int>(std::max<std::int64_t>(0, left.count())));
            int err = ETIMEDOUT;
            socklen_t len = sizeof err;
            if (rc == 1) ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
            rc = err == 0 ? 0 : -1;
            errno = err;
        }
        if (rc == 0) {
            const int one = 1;  // a command is one small write: send it now, not after Nagle's wait
            ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
            ::freeaddrinfo(found);
            return std::make_unique<TcpStream>(fd, name);
        }
        last = IoError{IoErrorKind::disconnected, errno, name + ": connect: " + std::strerror(errno)};
        ::close(fd);
    }
    ::freeaddrinfo(found);
    return tl::unexpected(last);
}

}  // namespace hilgate::net
