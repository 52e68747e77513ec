#include "drivers/serial/libserialport_port.hpp"

#include <fcntl.h>
#include <libserialport.h>
#include <termios.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>

#include "drivers/serial/termios_port.hpp"

namespace hilgate::serial {

namespace {

IoError sp_error(const std::string& what, sp_return code) {
    if (code == SP_ERR_FAIL) return error_from_errno(what, errno);
    char* message = sp_last_error_message();
    IoError e{code == SP_ERR_SUPP ? IoErrorKind::unsupported : IoErrorKind::io, 0,
              what + ": " + (message ? message : "libserialport error")};
    sp_free_error_message(message);
    return e;
}

// An FdStream whose fd belongs to libserialport: closing goes through sp_close and frees the port.
class LibSerialPortStream final : public FdStream {
  public:
    LibSerialPortStream(sp_port* port, int fd, std::string path)
        : FdStream(fd, std::move(path), [port](int) {
              sp_close(port);
              sp_free_port(port);
          }) {}
};

sp_parity to_sp(Parity p) {
    return p == Parity::none ? SP_PARITY_NONE : p == Parity::odd ? SP_PARITY_ODD : SP_PARITY_EVEN;
}
sp_flowcontrol to_sp(FlowControl f) {
    return f == FlowControl::none      ? SP_FLOWCONTROL_NONE
           : f == FlowControl::rts_cts ? SP_FLOWCONTROL_RTSCTS
                                       : SP_FLOWCONTROL_XONXOFF;
}

tl::expected<void, IoError> apply(sp_port* port, const SerialSettings& s, const std::string& path) {
    if (auto r = sp_set_baudrate(port, s.baud); r != SP_OK)
        return tl::unexpected(sp_error(path + ": baud", r));
    if (auto r = sp_set_bits(port, s.data_bits); r != SP_OK)
        return tl::unexpected(sp_error(path + ": bits", r));
    if (auto r = sp_set_parity(port, to_sp(s.parity)); r != SP_OK)
        return tl::unexpected(sp_error(path + ": parity", r));
    if (auto r = sp_set_stopbits(port, s.stop_bits); r != SP_OK)
        return tl::unexpected(sp_error(path + ": stop bits", r));
    if (auto r = sp_set_flowcontrol(port, to_sp(s.flow_control)); r != SP_OK)
        return tl::unexpected(sp_error(path + ": flow control", r));
    return {};
}

// libserialport leaves VMIN=0; with VMIN=1 and O_NONBLOCK, read() returns 0 only on hang-up.
tl::expected<void, IoError> make_hangup_detectable(int fd, const std::string& path) {
    termios t{};
    if (::tcgetattr(fd, &t) != 0) return tl::unexpected(error_from_errno(path + ": tcgetattr", errno));
    t.c_cc[VMIN] = 1;
    t.c_cc[VTIME] = 0;
    if (::tcsetattr(fd, TCSANOW, &t) != 0)
        return tl::unexpected(error_from_errno(path + ": tcsetattr", errno));
    const int flags = ::fcntl(fd, F_GETFL);
    if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0)
        return tl::unexpected(error_from_errno(path + ": fcntl", errno));
    return {};
}

std::string text_or_empty(const char* s) {
    return s ? s : "";
}

}  // namespace

tl::expected<std::unique_ptr<ByteStream>, IoError> open_libserialport(const std::string& path,
                                                                      const SerialSettings& settings) {
    char resolved[PATH_MAX];
    if (!::realpath(path.c_str(), resolved))
        return tl::unexpected(error_from_errno(path + ": realpath", errno));
    sp_port* port = nullptr;
    if (sp_get_port_by_name(resolved, &port) != SP_OK)
        return tl::unexpected(
            IoError{IoErrorKind::not_found, 0,
                    path + ": libserialport does not know " + resolved + " (not in /sys/class/tty)"});
    if (auto r = sp_open(port, SP_MODE_READ_WRITE); r != SP_OK) {
        IoError e = sp_error(path + ": open", r);
        sp_free_port(port);
        return tl::unexpected(e);
    }
    int fd = -1;
    sp_get_port_handle(port, &fd);
    auto stream = std::make_unique<LibSerialPortStream>(port, fd, path);
    if (auto ok = apply(port, settings, path); !ok) return tl::unexpected(ok.error());
    if (auto ok = make_hangup_detectable(fd, path); !ok) return tl::unexpected(ok.error());
    return stream;
}

tl::expected<std::vector<PortInfo>, IoError> list_ports() {
    sp_port** ports = nullptr;
    if (auto r = sp_list_ports(&ports); r != SP_OK) return tl::unexpected(sp_error("list ports", r));
    std::vector<PortInfo> out;
    for (sp_port** p = ports; *p; ++p) {
        PortInfo info;
        info.name = text_or_empty(sp_get_port_name(*p));
        info.description = text_or_empty(sp_get_port_description(*p));
        const sp_transport transport = sp_get_port_transport(*p);
        info.transport = transport == SP_TRANSPORT_USB         ? "usb"
                         : transport == SP_TRANSPORT_BLUETOOTH ? "bluetooth"
                                                               : "native";
        if (transport == SP_TRANSPORT_USB) {
            int vid = 0, pid = 0, bus = 0, address = 0;
            if (sp_get_port_usb_vid_pid(*p, &vid, &pid) == SP_OK) {
                info.usb_vid = vid;
                info.usb_pid = pid;
            }
            if (sp_get_port_usb_bus_address(*p, &bus, &address) == SP_OK) {
                info.usb_bus = bus;
                info.usb_address = address;
            }
            info.manufacturer = text_or_empty(sp_get_port_usb_manufacturer(*p));
            info.product = text_or_empty(sp_get_port_usb_product(*p));
            info.serial_number = text_or_empty(sp_get_port_usb_serial(*p));
        }
        out.push_back(std::move(info));
    }
    sp_free_port_list(ports);
    std::sort(out.begin(), out.end(), [](const PortInfo& a, const PortInfo& b) { return a.name < b.name; });
    return out;
}

}  // namespace hilgate::serial
