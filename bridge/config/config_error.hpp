#pragma once
// A configuration error found at start-up: printed as `file:line: message`, exit status 2.
#include <stdexcept>
#include <string>

namespace hilgate::config {

struct ConfigError : std::runtime_error {
    ConfigError(std::string file_, int line_, const std::string& msg)
        : std::runtime_error(file_ + ":" + std::to_string(line_) + ": " + msg), file(std::move(file_)), line(line_) {}
    std::string file;
    int line;
};

}  // namespace hilgate::config
