#include "bridge/stimulus/modbus_link.hpp"

#include <charconv>

#include "drivers/modbus/register_command.hpp"

namespace hilgate::stimulus {

namespace {

Error to_error(const modbus::ClientError& e) {
    switch (e.kind) {
        case modbus::Failure::exception: return {ErrorKind::device_error, e.message};
        case modbus::Failure::timeout: return {ErrorKind::no_answer, e.message};
        case modbus::Failure::crc:
        case modbus::Failure::other: return {ErrorKind::garbage, e.message};
        case modbus::Failure::link_down: break;
    }
    return {ErrorKind::link, e.message};
}

}  // namespace

Result<void> ModbusLink::send(std::string_view line) {
    reply_.reset();
    auto command = modbus::parse_register_command(line);
    // The profile's templates were checked when it was loaded: what fails here is a value that does not fit
    // the register, a set-point the device cannot be sent.
    if (!command) return tl::unexpected(Error{ErrorKind::device_error, command.error()});
    if (command->value) {
        if (auto ok = client_.write(command->entry, *command->value); !ok) return tl::unexpected(to_error(ok.error()));
        return {};
    }
    auto value = client_.read(command->entry);
    if (!value) return tl::unexpected(to_error(value.error()));
    char text[32];
    const auto end = std::to_chars(text, text + sizeof text, *value).ptr;
    reply_.emplace(text, end);
    return {};
}

Result<std::string> ModbusLink::receive(std::chrono::milliseconds) {
    if (!reply_) return tl::unexpected(Error{ErrorKind::no_answer, "nothing was read"});
    std::string out = std::move(*reply_);
    reply_.reset();
    return out;
}

Result<std::unique_ptr<LineLink>> open_modbus_link(const modbus::Link& link, int slave, std::chrono::milliseconds timeout) {
    auto client = modbus::RegisterClient::connect(link, slave, timeout);
    if (!client) return tl::unexpected(to_error(client.error()));
    return std::make_unique<ModbusLink>(std::move(*client));
}

}  // namespace hilgate::stimulus
