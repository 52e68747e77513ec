#include "drivers/libmodbus/register_client.hpp"

#include <modbus/modbus.h>
#include <algorithm>
#include <cerrno>

namespace hilgate::modbus {

void RegisterClient::Close::operator()(modbus_t* ctx) const {
    modbus_close(ctx);
    modbus_free(ctx);
}

tl::expected<RegisterClient, ClientError> RegisterClient::connect(const Link& link, int slave,
                                                                  std::chrono::milliseconds timeout) {
    auto ctx = new_context(link);
    if (!ctx) return tl::unexpected(ClientError{Failure::link_down, ctx.error()});
    RegisterClient client(*ctx, describe(link));
    modbus_set_error_recovery(*ctx, MODBUS_ERROR_RECOVERY_NONE);
    const auto ms = static_cast<std::uint32_t>(timeout.count());
    modbus_set_response_timeout(*ctx, ms / 1000, (ms % 1000) * 1000);
    if (modbus_set_slave(*ctx, slave) != 0 || modbus_connect(*ctx) != 0)
        return tl::unexpected(ClientError{Failure::link_down, client.where_ + ": " + modbus_strerror(errno)});
    if (auto mode = apply_serial_mode(*ctx, link); !mode)
        return tl::unexpected(ClientError{Failure::link_down, mode.error()});
    return client;
}

ClientError RegisterClient::error(const MapEntry& entry, int err) const {
    const auto kind = classify(err);
    if (kind == Failure::timeout || kind == Failure::crc || kind == Failure::other)
        modbus_flush(ctx_.get());  // a late answer must not be read as the answer to the next request
    return {kind, where_ + " " + std::string(to_string(entry.table)) + ":" + std::to_string(entry.address) + ": " +
                      modbus_strerror(err)};
}

tl::expected<double, ClientError> RegisterClient::read(const MapEntry& entry) {
    const int n = register_count(entry);
    std::uint16_t regs[4]{};
    std::uint8_t bits[4]{};
    int rc = -1;
    switch (entry.table) {
        case Table::coil: rc = modbus_read_bits(ctx_.get(), entry.address, n, bits); break;
        case Table::discrete: rc = modbus_read_input_bits(ctx_.get(), entry.address, n, bits); break;
        case Table::input: rc = modbus_read_input_registers(ctx_.get(), entry.address, n, regs); break;
        case Table::holding: rc = modbus_read_registers(ctx_.get(), entry.address, n, regs); break;
    }
    if (rc != n) return tl::unexpected(error(entry, rc < 0 ? errno : EMBBADDATA));
    if (is_bit_table(entry.table)) std::copy_n(bits, n, regs);
    auto v = decode(entry, std::span<const std::uint16_t>(regs, static_cast<std::size_t>(n)));
    if (!v) return tl::unexpected(ClientError{Failure::other, where_ + ": " + std::string(to_string(v.error()))});
    return *v;
}

tl::expected<void, ClientError> RegisterClient::write(const MapEntry& entry, double value) {
    std::uint16_t regs[4]{};
    const int n = register_count(entry);
    if (auto ok = encode(entry, value, regs); !ok)
        return tl::unexpected(ClientError{Failure::other, where_ + ": " + std::to_string(value) + " does not fit " +
                                                              std::string(to_string(entry.type)) + ": " +
                                                              std::string(to_string(ok.error()))});
    int rc = -1;
    if (entry.table == Table::coil) rc = modbus_write_bit(ctx_.get(), entry.address, regs[0] != 0) == 1 ? n : -1;
    else if (n == 1) rc = modbus_write_register(ctx_.get(), entry.address, regs[0]) == 1 ? n : -1;
    else rc = modbus_write_registers(ctx_.get(), entry.address, n, regs);
    if (rc != n) return tl::unexpected(error(entry, rc < 0 ? errno : EMBBADDATA));
    return {};
}

}  // namespace hilgate::modbus
