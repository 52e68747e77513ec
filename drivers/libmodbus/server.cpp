#include "drivers/libmodbus/server.hpp"

#include <poll.h>
#include <sys/eventfd.h>

#include <modbus/modbus.h>
#include <cerrno>

#include "drivers/libmodbus/tcp_server_loop.hpp"
#include "drivers/sched/placement.hpp"

namespace hilgate::modbus {

ModbusServer::ModbusServer(std::vector<MapEntry> map) : map_(std::move(map)), image_(image_for(map_)) {
    for (std::uint32_t i = 0; i < map_.size(); ++i) index_.emplace(map_[i].name, i);
    written_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    stop_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
}

ModbusServer::~ModbusServer() {
    stop();
    ::close(written_fd_);
    ::close(stop_fd_);
}

void ModbusServer::stop() {
    if (stopping_.exchange(true)) return;
    const std::uint64_t one = 1;
    [[maybe_unused]] auto n = ::write(stop_fd_, &one, sizeof one);
    if (tcp_thread_.joinable()) tcp_thread_.join();
    if (rtu_thread_.joinable()) rtu_thread_.join();
    tcp_.reset();
    for (modbus_t* ctx : {tcp_ctx_, rtu_ctx_}) {
        if (!ctx) continue;
        modbus_close(ctx);
        modbus_free(ctx);
    }
    tcp_ctx_ = rtu_ctx_ = nullptr;
}

std::optional<std::uint32_t> ModbusServer::index_of(std::string_view name) const {
    const auto it = index_.find(std::string(name));
    if (it == index_.end()) return std::nullopt;
    return it->second;
}

tl::expected<void, SetError> ModbusServer::set(std::uint32_t entry, double value) {
    if (entry >= map_.size()) return tl::unexpected(SetError::unknown_name);
    const MapEntry& e = map_[entry];
    const std::lock_guard lock(mutex_);
    if (faults_.frozen) return {};
    auto regs = image_.table(e.table).at(e.address, std::max<std::uint16_t>(register_count(e), 1));
    if (!encode(e, value, regs)) return tl::unexpected(SetError::codec);
    return {};
}

tl::expected<void, SetError> ModbusServer::set(std::string_view name, double value) {
    const auto i = index_of(name);
    if (!i) return tl::unexpected(SetError::unknown_name);
    return set(*i, value);
}

tl::expected<void, SetError> ModbusServer::set_string(std::string_view name, std::string_view text) {
    const auto i = index_of(name);
    if (!i) return tl::unexpected(SetError::unknown_name);
    const MapEntry& e = map_[*i];
    const std::lock_guard lock(mutex_);
    if (faults_.frozen) return {};
    if (!encode_string(e, text, image_.table(e.table).at(e.address, register_count(e))))
        return tl::unexpected(SetError::codec);
    return {};
}

tl::expected<void, SetError> ModbusServer::set_status(std::string_view name, Status status) {
    return set(std::string(name) + ".status", static_cast<double>(status));
}

std::optional<double> ModbusServer::get(std::string_view name) const {
    const auto i = index_of(name);
    if (!i) return std::nullopt;
    const MapEntry& e = map_[*i];
    const std::lock_guard lock(mutex_);
    const auto value =
        decode(e, image_.table(e.table).at(e.address, std::max<std::uint16_t>(register_count(e), 1)));
    if (!value) return std::nullopt;
    return *value;
}

void ModbusServer::set_faults(const ServerFaults& faults) {
    const std::lock_guard lock(mutex_);
    faults_ = faults;
}
ServerFaults ModbusServer::faults() const {
    const std::lock_guard lock(mutex_);
    return faults_;
}
ServerCounters ModbusServer::counters() const {
    const std::lock_guard lock(mutex_);
    return counters_;
}

ModbusServer::Served ModbusServer::serve(std::span<const std::uint8_t> pdu, PduBuffer& out) {
    Served served;
    {
        const std::lock_guard lock(mutex_);
        ++counters_.requests;
        if (faults_.no_response) {
            ++counters_.swallowed;
            return served;
        }
        if (faults_.exception_code != 0 && !pdu.empty()) {
            served.reply =
                exception_reply(pdu[0] & 0x7Fu, static_cast<ExceptionCode>(faults_.exception_code), out);
        } else {
            served.reply = handle_request(pdu, image_, out);
        }
        served.delay_ms = faults_.delay_ms;
        served.corrupt_crc = faults_.corrupt_crc;
        if (served.reply.length > 0) ++counters_.responses;
        if (served.reply.is_exception) ++counters_.exceptions;
        if (served.delay_ms) ++counters_.delayed;
    }
    if (served.reply.wrote) notify_written(served.reply);
    return served;
}

void ModbusServer::notify_written(const Reply& reply) {
    bool any = false;
    const std::uint32_t lo = reply.write_address, hi = lo + reply.write_count;
    for (std::uint32_t i = 0; i < map_.size(); ++i) {
        const MapEntry& e = map_[i];
        const std::uint32_t n = std::max<std::uint16_t>(register_count(e), 1);
        if (e.table != reply.write_table || e.address + n <= lo || e.address >= hi ||
            e.type == ValueType::string)
            continue;
        double value = 0;
        {
            const std::lock_guard lock(mutex_);
            value =
                decode(e, image_.table(e.table).at(e.address, static_cast<std::uint16_t>(n))).value_or(0.0);
        }
        const std::lock_guard push(written_push_);
        if (written_.push(WrittenValue{i, value})) {
            any = true;
        } else {
            const std::lock_guard lock(mutex_);
            ++counters_.writes_dropped;
        }
    }
    const std::uint64_t one = 1;
    if (any) [[maybe_unused]]
        auto n = ::write(written_fd_, &one, sizeof one);
}

tl::expected<void, std::string> ModbusServer::start_rtu(const RtuSlaveSettings& settings) {
    const Link link = settings.line;
    auto ctx = new_context(link);
    if (!ctx) return tl::unexpected(ctx.error());
    rtu_ctx_ = *ctx;
    modbus_set_slave(rtu_ctx_, settings.slave);
    modbus_set_error_recovery(rtu_ctx_, MODBUS_ERROR_RECOVERY_PROTOCOL);
    if (modbus_connect(rtu_ctx_) != 0) return tl::unexpected(describe(link) + ": " + modbus_strerror(errno));
    if (auto mode = apply_serial_mode(rtu_ctx_, link); !mode) return tl::unexpected(mode.error());
    modbus_set_indication_timeout(rtu_ctx_, 0, 200000);  // wake up to notice stop()
    rtu_thread_ = std::thread([this, slave = settings.slave] {
        sched::enter_worker_thread("hg-modbus-rtu");
        rtu_loop(rtu_ctx_, slave);
    });
    return {};
}

void ModbusServer::rtu_loop(modbus_t* ctx, int slave) {
    std::uint8_t adu[MODBUS_RTU_MAX_ADU_LENGTH];
    PduBuffer out{};
    while (!stopping_.load()) {
        const int rc = modbus_receive(ctx, adu);
        if (rc <= 0) {
            // 0: a frame for another slave; ETIMEDOUT: idle line; anything else is garbage on the line.
            if (rc < 0 && errno != ETIMEDOUT) {
                const std::lock_guard lock(mutex_);
                ++counters_.rtu_errors;
            }
            continue;
        }
        if (rc < 4) continue;
        const Served served =
            serve(std::span<const std::uint8_t>(adu + 1, static_cast<std::size_t>(rc - 3)), out);
        if (served.reply.length == 0 || adu[0] == MODBUS_BROADCAST_ADDRESS) continue;
        if (served.delay_ms) {
            pollfd p{stop_fd_, POLLIN, 0};
            if (::poll(&p, 1, static_cast<int>(served.delay_ms)) > 0) break;
        }
        std::array<std::uint8_t, kMaxRtuAdu> frame{};
        if (served.corrupt_crc) {
            const std::size_t n = rtu_response(static_cast<std::uint8_t>(slave),
                                               std::span(out).first(served.reply.length), frame, true);
            [[maybe_unused]] auto w = ::write(modbus_get_socket(ctx), frame.data(), n);
            const std::lock_guard lock(mutex_);
            ++counters_.corrupted;
            continue;
        }
        // libmodbus adds the CRC and drives RTS in RS-485 mode; its raw sender takes [slave, PDU].
        frame[0] = static_cast<std::uint8_t>(slave);
        std::copy_n(out.begin(), served.reply.length, frame.begin() + 1);
        modbus_send_raw_request(ctx, frame.data(), static_cast<int>(served.reply.length + 1));
    }
}

}  // namespace hilgate::modbus
