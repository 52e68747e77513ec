// `hilgate ctl SOCKET REQUEST...`: talks to a running `hilgate run` / `demo` over its control socket.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "bridge/cli/command.hpp"

namespace hilgate::cli {

std::string ctl_manual() {
    return R"(hilgate ctl - control a running bench

SYNOPSIS
  hilgate ctl SOCKET status | list | snapshot | clear
  hilgate ctl SOCKET inject target=SENSOR.OUTPUT type=TYPE [KEY=VALUE...] [start_s=S] [for_s=S]

DESCRIPTION
  SOCKET is the [bench] control_socket of the run (the demo's is /tmp/hilgate-demo/control.sock).
  status     JSON: every parameter's health, measured and reference values, residual, ratio, bias; bus counters
  list       JSON: the fault windows, scheduled and injected, with the ones active now
  snapshot   the live status table as text
  inject     adds a fault with the same keys and checks as a [[fault]] entry; start_s (default 0) and for_s
             (default: until cleared) count from now
  clear      removes every fault injected at run time

EXAMPLES
  hilgate ctl /tmp/hilgate-demo/control.sock inject target=adc.cas_mps type=bias value=8 for_s=30
  hilgate ctl /tmp/hilgate-demo/control.sock inject target=hdg.heading_deg type=ssm ssm=1 for_s=10
  hilgate ctl /tmp/hilgate-demo/control.sock status

EXIT STATUS
  0 the request was accepted; 1 the bench refused it (the reply says why); 2 no bench at SOCKET.
)";
}

int run_ctl(int argc, char** argv) {
    CLI::App app{"control a running bench", "hilgate ctl"};
    std::string path;
    std::vector<std::string> words;
    app.add_option("SOCKET", path, "the bench's control socket")->required();
    app.add_option("REQUEST", words, "status | list | snapshot | clear | inject KEY=VALUE...")->required();
    if (!parse(app, argc, argv, ctl_manual())) return 0;
    std::string request;
    for (const auto& w : words) request += (request.empty() ? "" : " ") + w;
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path.size() >= sizeof addr.sun_path) throw UsageError("socket path too long");
    std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
    const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0 || connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        const std::string why = std::strerror(errno);
        if (fd >= 0) close(fd);
        throw UsageError("no bench at " + path + ": " + why);
    }
    request += '\n';
    if (write(fd, request.data(), request.size()) != static_cast<ssize_t>(request.size())) {
        close(fd);
        throw UsageError("cannot send to " + path);
    }
    std::string reply;
    char buffer[4096];
    for (ssize_t n; (n = read(fd, buffer, sizeof buffer)) > 0;) reply.append(buffer, static_cast<std::size_t>(n));
    close(fd);
    std::cout << reply;
    return reply.find("\"ok\":true") != std::string::npos ? 0 : 1;
}

}  // namespace hilgate::cli
