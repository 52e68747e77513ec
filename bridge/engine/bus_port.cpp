#include "bridge/engine/bus_port.hpp"

#include "bridge/config/config_error.hpp"

namespace hilgate::engine {

void BusPort::unsupported(const config::Binding& b, std::string_view what) const {
    throw config::ConfigError(b.file, b.line,
                              "bus '" + bus_->name + "' (kind " + std::string(config::to_string(bus_->kind)) +
                                  ") cannot carry " + std::string(what));
}

Intervals BusPort::bind_input(std::size_t, const config::ParameterConfig&, const config::Binding& b) {
    unsupported(b, "a source binding");
}

void BusPort::bind_output(std::size_t, const config::ParameterConfig&, const config::Binding& b) {
    unsupported(b, "a publish binding");
}

void BusPort::emulate(std::size_t, double, double, const WordFault&) {}

}  // namespace hilgate::engine
