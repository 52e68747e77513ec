#include "drivers/serial/virtual_bus.hpp"

#include <fcntl.h>
#include <pty.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>

#include "drivers/serial/termios_port.hpp"

namespace hilgate::serial {

namespace {
std::string read_link(const std::string& link) {
    char target[PATH_MAX];
    const ssize_t n = ::readlink(link.c_str(), target, sizeof target - 1);
    return n > 0 ? std::string(target, static_cast<std::size_t>(n)) : std::string();
}
}  // namespace

tl::expected<std::unique_ptr<VirtualSerialBus>, IoError> VirtualSerialBus::create(
    const std::string& link, const SerialSettings& settings) {
    int master = -1, slave = -1;
    if (::openpty(&master, &slave, nullptr, nullptr, nullptr) != 0)
        return tl::unexpected(error_from_errno(link + ": openpty", errno));
    const char* name = ::ttyname(slave);
    const std::string slave_path = name ? name : "";
    auto fail = [&](IoError e) {
        ::close(master);
        ::close(slave);
        return tl::unexpected(std::move(e));
    };
    if (slave_path.empty()) return fail(error_from_errno(link + ": ttyname", errno));
    if (auto ok = configure_tty(slave, settings, slave_path); !ok) return fail(ok.error());
    ::fcntl(master, F_SETFD, FD_CLOEXEC);
    ::fcntl(slave, F_SETFD, FD_CLOEXEC);
    if (::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK) != 0)
        return fail(error_from_errno(link + ": fcntl", errno));
    struct stat st {};
    if (::lstat(link.c_str(), &st) == 0) {
        if (!S_ISLNK(st.st_mode))
            return fail(
                IoError{IoErrorKind::busy, EEXIST, link + ": exists and is not a symlink; not replacing it"});
        ::unlink(link.c_str());
    }
    if (::symlink(slave_path.c_str(), link.c_str()) != 0)
        return fail(error_from_errno(link + ": symlink", errno));
    return std::unique_ptr<VirtualSerialBus>(new VirtualSerialBus(master, slave, slave_path, link));
}

VirtualSerialBus::~VirtualSerialBus() {
    if (read_link(link_) == slave_path_) ::unlink(link_.c_str());  // only our own link
    ::close(master_);
    ::close(slave_);
}

tl::expected<std::size_t, IoError> VirtualSerialBus::read(std::span<std::byte> out) {
    return fd_read(master_, out, link_);
}

tl::expected<std::size_t, IoError> VirtualSerialBus::write(std::span<const std::byte> in) {
    return fd_write(master_, in, link_);
}

}  // namespace hilgate::serial
