// `hilgate ports`: the serial ports libserialport finds, with their USB identity (for udev rules and
// configs).
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <iostream>
#include <nlohmann/json.hpp>

#include "bridge/cli/command.hpp"
#include "drivers/serial/libserialport_port.hpp"

namespace hilgate::cli {

std::string ports_manual() {
    return R"(hilgate ports - list serial ports

SYNOPSIS
  hilgate ports [--json]

DESCRIPTION
  Lists the serial ports libserialport enumerates (from /sys/class/tty): name, description, transport
  (native, usb, bluetooth) and, for USB adapters, VID:PID, manufacturer, product, serial number and bus
  address. The VID:PID and serial number are what udev/60-hilgate-serial.rules matches to give an adapter
  a stable name under /dev/hilgate/. Ptys (virtual buses) are not listed: they are not in /sys/class/tty.

OPTIONS
  --json    one JSON array of objects with the same fields (null where unknown)

EXAMPLES
  hilgate ports
  hilgate ports --json | jq '.[] | select(.usb_vid == "0403")'

EXIT CODES
  0 listed (possibly none), 2 enumeration failed
)";
}

namespace {
std::string hex4(const std::optional<int>& v) {
    return v ? fmt::format("{:04x}", *v) : "";
}
nlohmann::ordered_json text_or_null(const std::string& s) {
    return s.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(s);
}
}  // namespace

int run_ports(int argc, char** argv) {
    CLI::App app{"list serial ports", "hilgate ports"};
    bool json = false;
    app.add_flag("--json", json);
    if (!parse(app, argc, argv, ports_manual())) return 0;
    auto ports = serial::list_ports();
    if (!ports) throw UsageError(ports.error().message);
    if (json) {
        auto out = nlohmann::ordered_json::array();
        for (const auto& p : *ports) {
            nlohmann::ordered_json j;
            j["name"] = p.name;
            j["description"] = text_or_null(p.description);
            j["transport"] = p.transport;
            j["usb_vid"] = text_or_null(hex4(p.usb_vid));
            j["usb_pid"] = text_or_null(hex4(p.usb_pid));
            j["manufacturer"] = text_or_null(p.manufacturer);
            j["product"] = text_or_null(p.product);
            j["serial_number"] = text_or_null(p.serial_number);
            j["usb_bus"] = p.usb_bus ? nlohmann::ordered_json(*p.usb_bus) : nlohmann::ordered_json(nullptr);
            j["usb_address"] =
                p.usb_address ? nlohmann::ordered_json(*p.usb_address) : nlohmann::ordered_json(nullptr);
            out.push_back(j);
        }
        std::cout << out.dump() << '\n';
        return 0;
    }
    if (ports->empty()) {
        std::cout << "no serial ports found\n";
        return 0;
    }
    std::cout << fmt::format("{:<16} {:<9} {:<9} {:<16} {:<20} {:<16} {}\n", "NAME", "TRANSPORT", "VID:PID",
                             "SERIAL", "MANUFACTURER", "PRODUCT", "DESCRIPTION");
    for (const auto& p : *ports) {
        const std::string id = p.usb_vid ? hex4(p.usb_vid) + ":" + hex4(p.usb_pid) : "-";
        std::cout << fmt::format("{:<16} {:<9} {:<9} {:<16} {:<20} {:<16} {}\n", p.name, p.transport, id,
                                 p.serial_number.empty() ? "-" : p.serial_number,
                                 p.manufacturer.empty() ? "-" : p.manufacturer,
                                 p.product.empty() ? "-" : p.product, p.description);
    }
    return 0;
}

}  // namespace hilgate::cli
