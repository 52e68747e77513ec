#pragma once
// Open a serial port by path, picking the backend: ptys (and anything libserialport does not know) go to
// termios, real ports to libserialport.
#include <memory>
#include <optional>
#include <string>

#include "drivers/serial/byte_stream.hpp"

namespace hilgate::serial {

enum class Backend : unsigned char { automatic, libserialport, termios };
std::optional<Backend> parse_backend(std::string_view text);  // "auto" | "libserialport" | "termios"

// True for /dev/pts/N and /dev/ptmx (after resolving symlinks): libserialport cannot open those.
bool is_pty(const std::string& path);

tl::expected<std::unique_ptr<ByteStream>, IoError> open_serial(const std::string& path,
                                                               const SerialSettings& settings,
                                                               Backend backend = Backend::automatic);

}  // namespace hilgate::serial
