#pragma once
// A virtual serial bus created by hilgate: a pty pair from openpty(). hilgate talks on the master side; the
// slave's path (/dev/pts/N, different every run) is published as a stable symlink the configuration names, so
// the system under test or another tool can open it like a serial port. The symlink goes away on close.
#include <memory>
#include <string>

#include "drivers/serial/byte_stream.hpp"

namespace hilgate::serial {

class VirtualSerialBus final : public ByteStream {
  public:
    // Creates the pair and the symlink `link`. A stale symlink left by an earlier run is replaced; any other
    // file at `link` is an error (never clobbered).
    static tl::expected<std::unique_ptr<VirtualSerialBus>, IoError> create(
        const std::string& link, const SerialSettings& settings = {});
    ~VirtualSerialBus() override;
    VirtualSerialBus(const VirtualSerialBus&) = delete;
    VirtualSerialBus& operator=(const VirtualSerialBus&) = delete;

    int fd() const override { return master_; }
    tl::expected<std::size_t, IoError> read(std::span<std::byte> out) override;
    tl::expected<std::size_t, IoError> write(std::span<const std::byte> in) override;
    std::string_view path() const override { return link_; }
    const std::string& slave_path() const { return slave_path_; }

  private:
    VirtualSerialBus(int master, int slave, std::string slave_path, std::string link)
        : master_(master), slave_(slave), slave_path_(std::move(slave_path)), link_(std::move(link)) {}

    int master_;
    int slave_;  // held open so the pty keeps its raw settings and the master never sees EIO between clients
    std::string slave_path_;
    std::string link_;
};

}  // namespace hilgate::serial
