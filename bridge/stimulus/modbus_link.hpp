#pragma once
// A stimulus device behind Modbus (a PLC in front of a pressure controller, a chamber, a table's drive): its
// profile says `transport = "modbus"` and its commands are register expressions (drivers/modbus/
// register_command.hpp) instead of SCPI text. This link carries them over the Modbus client, so one Session
// drives either kind: a write is a command, a read is a query whose reply is the value as text, and an
// exception response is the device refusing the command (what a SCPI device's error queue says).
#include <memory>
#include <optional>

#include "bridge/stimulus/session.hpp"
#include "drivers/libmodbus/register_client.hpp"

namespace hilgate::stimulus {

class ModbusLink final : public LineLink {
  public:
    explicit ModbusLink(modbus::RegisterClient client) : client_(std::move(client)) {}
    Result<void> send(std::string_view line) override;
    Result<std::string> receive(std::chrono::milliseconds timeout) override;

  private:
    modbus::RegisterClient client_;
    std::optional<std::string> reply_;  // the last read's value, until received
};

Result<std::unique_ptr<LineLink>> open_modbus_link(const modbus::Link& link, int slave, std::chrono::milliseconds timeout);

}  // namespace hilgate::stimulus
