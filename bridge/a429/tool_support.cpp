#include "bridge/a429/tool_support.hpp"

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>

#include "bridge/cli/command.hpp"

namespace hilgate::a429 {

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) {
    g_stop = true;
}
}  // namespace

void install_stop_signals() {
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    std::signal(SIGPIPE, SIG_IGN);
}

bool stop_requested() {
    return g_stop;
}

void PortOptions::add_to(CLI::App& app) {
    app.add_option("--framing", framing, "cobs | sync7 | ascii | raw-le | raw-be")->required();
    app.add_option("--label-order", label_order, "how the converter presents labels: wire | readable");
    app.add_option("--byte-order", byte_order, "byte order of the word in cobs records: le | be");
    app.add_option("--baud", baud, "baud rate of a real port (ignored by ptys)");
    app.add_option("--format", frame, "data bits, parity, stop bits, e.g. 8N1");
    app.add_option("--flow", flow, "none | rtscts | xonxoff");
    app.add_option("--backend", backend, "auto | libserialport | termios");
}

serial::SerialSettings PortOptions::settings() const {
    auto s = serial::parse_settings(baud, frame, flow);
    if (!s) throw cli::UsageError(s.error());
    return *s;
}

serial::Backend PortOptions::backend_kind() const {
    const auto b = serial::parse_backend(backend);
    if (!b) throw cli::UsageError("--backend must be auto, libserialport or termios, not '" + backend + "'");
    return *b;
}

std::unique_ptr<Framer> PortOptions::make() const {
    FramerOptions options;
    const auto order = parse_label_order(label_order);
    if (!order) throw cli::UsageError("--label-order must be wire or readable, not '" + label_order + "'");
    options.label_order = *order;
    if (byte_order != "le" && byte_order != "be")
        throw cli::UsageError("--byte-order must be le or be, not '" + byte_order + "'");
    options.byte_order = byte_order == "le" ? ByteOrder::little : ByteOrder::big;
    auto framer = make_framer(framing, options);
    if (!framer) throw cli::UsageError(framer.error());
    return std::move(*framer);
}

}  // namespace hilgate::a429
