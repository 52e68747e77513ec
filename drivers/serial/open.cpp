#include "drivers/serial/open.hpp"

#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <climits>
#include <cstdlib>

#include "drivers/serial/libserialport_port.hpp"
#include "drivers/serial/termios_port.hpp"

namespace hilgate::serial {

std::optional<Backend> parse_backend(std::string_view text) {
    if (text == "auto") return Backend::automatic;
    if (text == "libserialport") return Backend::libserialport;
    if (text == "termios") return Backend::termios;
    return std::nullopt;
}

bool is_pty(const std::string& path) {
    char resolved[PATH_MAX];
    if (!::realpath(path.c_str(), resolved)) return false;
    struct stat st {};
    if (::stat(resolved, &st) != 0 || !S_ISCHR(st.st_mode)) return false;
    // Unix98 pty slaves are majors 136-143; /dev/ptmx is 5:2.
    const unsigned major_number = major(st.st_rdev);
    return (major_number >= 136 && major_number <= 143) || (major_number == 5 && minor(st.st_rdev) == 2);
}

tl::expected<std::unique_ptr<ByteStream>, IoError> open_serial(const std::string& path,
                                                               const SerialSettings& settings,
                                                               Backend backend) {
    if (backend == Backend::termios) return open_termios(path, settings);
    if (backend == Backend::libserialport) return open_libserialport(path, settings);
    if (is_pty(path)) return open_termios(path, settings);
    auto port = open_libserialport(path, settings);
    // A tty libserialport has no sysfs entry for (USB gadget, some virtual drivers) still works through
    // termios.
    if (!port && port.error().kind == IoErrorKind::not_found && ::access(path.c_str(), F_OK) == 0)
        return open_termios(path, settings);
    return port;
}

}  // namespace hilgate::serial
