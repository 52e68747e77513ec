#pragma once
// What `hilgate emulate a429` and `hilgate monitor a429` share: the port and framing options, opening the
// port with the right backend, and a stop flag set by SIGINT/SIGTERM so both exit cleanly (symlinks removed).
#include <memory>
#include <string>

#include "drivers/arinc429/framer.hpp"
#include "drivers/serial/byte_stream.hpp"
#include "drivers/serial/open.hpp"

namespace CLI {
class App;
}

namespace hilgate::a429 {

struct PortOptions {
    std::string framing;
    std::string label_order = "wire";
    std::string byte_order = "le";
    int baud = 921600;
    std::string frame = "8N1";
    std::string flow = "none";
    std::string backend = "auto";

    void add_to(CLI::App& app);
    // Throw cli::UsageError on bad values.
    serial::SerialSettings settings() const;
    serial::Backend backend_kind() const;
    std::unique_ptr<Framer> make() const;
};

void install_stop_signals();
bool stop_requested();

}  // namespace hilgate::a429
