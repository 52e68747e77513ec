#pragma once
// The termios backend: any tty the kernel gives us (ptys, ports libserialport refuses). The fd is put in raw
// mode, non-blocking, with VMIN=1 so that read() returning 0 means hang-up and never "no data".
#include <functional>
#include <memory>
#include <string>

#include "drivers/serial/byte_stream.hpp"

namespace hilgate::serial {

// read()/write() on a non-blocking tty fd with errors mapped to IoError; shared by every fd-based backend.
tl::expected<std::size_t, IoError> fd_read(int fd, std::span<std::byte> out, std::string_view path);
tl::expected<std::size_t, IoError> fd_write(int fd, std::span<const std::byte> in, std::string_view path);

// Raw mode plus the settings; a baud rate termios has no B-constant for is `unsupported`.
tl::expected<void, IoError> configure_tty(int fd, const SerialSettings& settings, std::string_view path);

// A stream on a non-blocking tty fd. How the fd is released is a hook: ::close by default, the backend's own
// close when a library owns the fd (libserialport's sp_close + sp_free_port).
class FdStream : public ByteStream {
  public:
    using CloseHook = std::function<void(int fd)>;
    FdStream(int fd, std::string path, CloseHook close = {})
        : fd_(fd), path_(std::move(path)), close_(std::move(close)) {}
    ~FdStream() override;
    FdStream(const FdStream&) = delete;
    FdStream& operator=(const FdStream&) = delete;
    int fd() const override { return fd_; }
    tl::expected<std::size_t, IoError> read(std::span<std::byte> out) override {
        return fd_read(fd_, out, path_);
    }
    tl::expected<std::size_t, IoError> write(std::span<const std::byte> in) override {
        return fd_write(fd_, in, path_);
    }
    std::string_view path() const override { return path_; }

  private:
    int fd_;
    std::string path_;
    CloseHook close_;
};

tl::expected<std::unique_ptr<ByteStream>, IoError> open_termios(const std::string& path,
                                                                const SerialSettings& settings);

}  // namespace hilgate::serial
