#pragma once
// A TCP client connection as a serial::ByteStream: an instrument's raw SCPI socket (port 5025 and the like)
// is one more byte stream, read and written with the same deadlines as a serial port.
#include <memory>
#include <string>

#include "drivers/serial/byte_stream.hpp"

namespace hilgate::net {

// Connects (with a deadline) to host:port; the stream is non-blocking. A refused or timed-out connection is
// `disconnected`, an unknown host `not_found`.
tl::expected<std::unique_ptr<serial::ByteStream>, serial::IoError> connect_tcp(const std::string& host, int port,
                                                                               serial::Clock::time_point deadline);

}  // namespace hilgate::net
