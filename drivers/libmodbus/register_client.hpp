#pragma once
// One blocking Modbus master conversation for a worker thread that asks and waits (a stimulus device): read or
// write one register entry at a time, each failure classified as the pollers classify theirs. Never on the
// frame path.
#include <chrono>
#include <memory>
#include <string>

#include <tl/expected.hpp>

#include "drivers/libmodbus/link.hpp"
#include "drivers/modbus/register_map.hpp"

namespace hilgate::modbus {

struct ClientError {
    Failure kind;
    std::string message;  // libmodbus's text, with the link and the register
};

class RegisterClient {
  public:
    // Connects (TCP, or opens the serial line) and addresses `slave`; `timeout` is the response timeout.
    static tl::expected<RegisterClient, ClientError> connect(const Link& link, int slave,
                                                             std::chrono::milliseconds timeout);
    tl::expected<double, ClientError> read(const MapEntry& entry);
    // Holding registers (FC 6 for one, FC 16 for more) or a coil (FC 5).
    tl::expected<void, ClientError> write(const MapEntry& entry, double value);
    const std::string& where() const { return where_; }

  private:
    struct Close {
        void operator()(modbus_t* ctx) const;
    };
    RegisterClient(modbus_t* ctx, std::string where) : ctx_(ctx), where_(std::move(where)) {}
    ClientError error(const MapEntry& entry, int err) const;
    std::unique_ptr<modbus_t, Close> ctx_;
    std::string where_;
};

}  // namespace hilgate::modbus
