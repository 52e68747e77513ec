#include "drivers/serial/termios_port.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <utility>

namespace hilgate::serial {

namespace {
constexpr std::array<std::pair<int, speed_t>, 22> kSpeeds{{
    {50, B50},           {75, B75},           {110, B110},       {300, B300},         {600, B600},
    {1200, B1200},       {2400, B2400},       {4800, B4800},     {9600, B9600},       {19200, B19200},
    {38400, B38400},     {57600, B57600},     {115200, B115200}, {230400, B230400},   {460800, B460800},
    {500000, B500000},   {576000, B576000},   {921600, B921600}, {1000000, B1000000}, {1500000, B1500000},
    {2000000, B2000000}, {3000000, B3000000},
}};
}  // namespace

tl::expected<std::size_t, IoError> fd_read(int fd, std::span<std::byte> out, std::string_view path) {
    const ssize_t n = ::read(fd, out.data(), out.size());
    if (n > 0) return static_cast<std::size_t>(n);
    if (n == 0) return tl::unexpected(IoError{IoErrorKind::disconnected, 0, std::string(path) + ": hang-up"});
    if (errno == EAGAIN || errno == EINTR) return 0;
    return tl::unexpected(error_from_errno(std::string(path) + ": read", errno));
}

tl::expected<std::size_t, IoError> fd_write(int fd, std::span<const std::byte> in, std::string_view path) {
    const ssize_t n = ::write(fd, in.data(), in.size());
    if (n >= 0) return static_cast<std::size_t>(n);
    if (errno == EAGAIN || errno == EINTR) return 0;
    return tl::unexpected(error_from_errno(std::string(path) + ": write", errno));
}

tl::expected<void, IoError> configure_tty(int fd, const SerialSettings& s, std::string_view path) {
    termios t{};
    if (::tcgetattr(fd, &t) != 0)
        return tl::unexpected(error_from_errno(std::string(path) + ": tcgetattr", errno));
    ::cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
    constexpr std::array<tcflag_t, 4> kSizes{CS5, CS6, CS7, CS8};
    if (s.data_bits < 5 || s.data_bits > 8 || (s.stop_bits != 1 && s.stop_bits != 2))
        return tl::unexpected(IoError{IoErrorKind::unsupported, 0, std::string(path) + ": frame format"});
    t.c_cflag |= kSizes[static_cast<std::size_t>(s.data_bits - 5)];
    if (s.stop_bits == 2) t.c_cflag |= CSTOPB;
    if (s.parity != Parity::none) t.c_cflag |= PARENB | (s.parity == Parity::odd ? PARODD : 0);
    if (s.flow_control == FlowControl::rts_cts) t.c_cflag |= CRTSCTS;
    if (s.flow_control == FlowControl::xon_xoff) t.c_iflag |= IXON | IXOFF;
    t.c_cc[VMIN] = 1;  // with O_NONBLOCK: EAGAIN when empty, 0 only on hang-up
    t.c_cc[VTIME] = 0;
    speed_t speed = 0;
    for (const auto& [baud, constant] : kSpeeds)
        if (baud == s.baud) speed = constant;
    if (speed == 0)
        return tl::unexpected(
            IoError{IoErrorKind::unsupported, 0,
                    std::string(path) + ": no termios constant for " + std::to_string(s.baud) + " baud"});
    ::cfsetispeed(&t, speed);
    ::cfsetospeed(&t, speed);
    if (::tcsetattr(fd, TCSANOW, &t) != 0)
        return tl::unexpected(error_from_errno(std::string(path) + ": tcsetattr", errno));
    return {};
}

FdStream::~FdStream() {
    if (close_)
        close_(fd_);  // called even for fd -1: the hook may own more than the fd
    else if (fd_ >= 0)
        ::close(fd_);
}

tl::expected<std::unique_ptr<ByteStream>, IoError> open_termios(const std::string& path,
                                                                const SerialSettings& settings) {
    const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return tl::unexpected(error_from_errno(path + ": open", errno));
    auto stream = std::make_unique<FdStream>(fd, path);
    if (!::isatty(fd)) return tl::unexpected(IoError{IoErrorKind::unsupported, ENOTTY, path + ": not a tty"});
    if (auto ok = configure_tty(fd, settings, path); !ok) return tl::unexpected(ok.error());
    return stream;
}

}  // namespace hilgate::serial
