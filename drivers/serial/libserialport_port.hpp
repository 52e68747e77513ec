#pragma once
// The libserialport backend for real ports (/dev/ttyUSB*, /dev/ttyACM*, /dev/ttyS*). libserialport opens and
// configures the port; reads and writes then go straight to its fd (sp_get_port_handle), because
// sp_nonblocking_read cannot tell "no data" from a hang-up.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/serial/byte_stream.hpp"

namespace hilgate::serial {

// Resolves udev symlinks with realpath first: libserialport looks the name up under /sys/class/tty/ and fails
// on a symlink otherwise. `not_found` also when libserialport does not know the device (e.g. a pty).
tl::expected<std::unique_ptr<ByteStream>, IoError> open_libserialport(const std::string& path,
                                                                      const SerialSettings& settings);

struct PortInfo {
    std::string name;  // /dev/ttyUSB0
    std::string description;
    std::string transport;  // native | usb | bluetooth
    std::optional<int> usb_vid, usb_pid;
    std::string manufacturer, product, serial_number;
    std::optional<int> usb_bus, usb_address;
};

// Every port libserialport enumerates (it reads /sys/class/tty), sorted by name.
tl::expected<std::vector<PortInfo>, IoError> list_ports();

}  // namespace hilgate::serial
