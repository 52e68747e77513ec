#include "drivers/serial/byte_stream.hpp"

#include <poll.h>

#include <cerrno>
#include <cstring>

namespace hilgate::serial {

std::string_view to_string(IoErrorKind kind) {
    switch (kind) {
        case IoErrorKind::not_found:
            return "not found";
        case IoErrorKind::permission:
            return "permission denied";
        case IoErrorKind::busy:
            return "busy";
        case IoErrorKind::unsupported:
            return "unsupported";
        case IoErrorKind::disconnected:
            return "disconnected";
        case IoErrorKind::io:
            return "i/o error";
    }
    return "?";
}

IoError error_from_errno(std::string_view what, int err) {
    IoErrorKind kind = IoErrorKind::io;
    switch (err) {
        case ENOENT:
        case ENOTDIR:
            kind = IoErrorKind::not_found;
            break;
        case EACCES:
        case EPERM:
            kind = IoErrorKind::permission;
            break;
        case EBUSY:
            kind = IoErrorKind::busy;
            break;
        case EIO:
        case ENXIO:
        case ENODEV:
        case EPIPE:
            kind = IoErrorKind::disconnected;
            break;
        case EINVAL:
        case ENOTTY:
            kind = IoErrorKind::unsupported;
            break;
        default:
            break;
    }
    return IoError{kind, err, std::string(what) + ": " + std::strerror(err)};
}

namespace {
// Milliseconds left until `deadline`, rounded up so poll never spins on a sub-millisecond remainder.
int ms_until(Clock::time_point deadline) {
    const auto left = deadline - Clock::now();
    if (left <= Clock::duration::zero()) return 0;
    return static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(left).count());
}

tl::expected<bool, IoError> wait_fd(int fd, short events, Clock::time_point deadline, std::string_view path) {
    if (fd < 0) return false;
    pollfd p{fd, events, 0};
    const int n = ::poll(&p, 1, ms_until(deadline));
    if (n < 0) {
        if (errno == EINTR) return false;
        return tl::unexpected(error_from_errno(std::string(path) + ": poll", errno));
    }
    return n > 0;
}
}  // namespace

tl::expected<std::size_t, IoError> ByteStream::read_for(std::span<std::byte> out,
                                                        Clock::time_point deadline) {
    for (;;) {
        auto got = read(out);
        if (!got || *got > 0) return got;
        if (Clock::now() >= deadline) return 0;
        auto ready = wait_fd(fd(), POLLIN, deadline, path());
        if (!ready) return tl::unexpected(ready.error());
        if (fd() < 0 && Clock::now() < deadline) ::poll(nullptr, 0, std::min(ms_until(deadline), 50));
    }
}

tl::expected<std::size_t, IoError> ByteStream::write_all(std::span<const std::byte> in,
                                                         Clock::time_point deadline) {
    std::size_t done = 0;
    while (done < in.size()) {
        auto n = write(in.subspan(done));
        if (!n) return tl::unexpected(n.error());
        done += *n;
        if (done == in.size() || Clock::now() >= deadline) break;
        if (*n == 0) {
            auto ready = wait_fd(fd(), POLLOUT, deadline, path());
            if (!ready) return tl::unexpected(ready.error());
            if (fd() < 0) break;
        }
    }
    return done;
}

tl::expected<SerialSettings, std::string> parse_settings(int baud, std::string_view frame,
                                                         std::string_view flow) {
    SerialSettings s;
    if (baud <= 0) return tl::unexpected(std::string("baud rate must be positive"));
    s.baud = baud;
    if (frame.size() != 3 || frame[0] < '5' || frame[0] > '8' || (frame[2] != '1' && frame[2] != '2'))
        return tl::unexpected("frame format '" + std::string(frame) +
                              "' is not like 8N1 (data bits 5-8, N|E|O, 1|2)");
    s.data_bits = frame[0] - '0';
    s.stop_bits = frame[2] - '0';
    switch (frame[1]) {
        case 'N':
        case 'n':
            s.parity = Parity::none;
            break;
        case 'E':
        case 'e':
            s.parity = Parity::even;
            break;
        case 'O':
        case 'o':
            s.parity = Parity::odd;
            break;
        default:
            return tl::unexpected("parity in '" + std::string(frame) + "' must be N, E or O");
    }
    if (flow == "none")
        s.flow_control = FlowControl::none;
    else if (flow == "rtscts")
        s.flow_control = FlowControl::rts_cts;
    else if (flow == "xonxoff")
        s.flow_control = FlowControl::xon_xoff;
    else
        return tl::unexpected("flow control '" + std::string(flow) + "' must be none, rtscts or xonxoff");
    return s;
}

}  // namespace hilgate::serial
