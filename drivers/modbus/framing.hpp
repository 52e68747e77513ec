#pragma once
// Modbus application data units: the TCP MBAP header (framed by its length field, so an unknown function code
// cannot desynchronise the stream) and the RTU address + CRC-16 envelope.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "drivers/modbus/request.hpp"

namespace hilgate::modbus {

inline constexpr std::size_t kMbapHeader = 7;
inline constexpr std::size_t kMaxTcpAdu = kMbapHeader - 1 + kMaxPdu + 1;  // 260
inline constexpr std::size_t kMaxRtuAdu = 1 + kMaxPdu + 2;                // 256

// CRC-16/MODBUS (poly 0x8005 reflected = 0xA001, init 0xFFFF); sent low byte first.
std::uint16_t crc16(std::span<const std::uint8_t> bytes);

struct TcpRequest {
    std::uint16_t transaction = 0;
    std::uint8_t unit = 0;
    std::span<const std::uint8_t> pdu;
};

enum class FrameError : std::uint8_t { bad_protocol_id, bad_length };

// Accumulates a TCP byte stream and cuts it into requests. On a FrameError the stream cannot be
// resynchronised: the connection must be closed.
class MbapFramer {
  public:
    // Free space to receive into; call commit(n) after n bytes arrived.
    std::span<std::uint8_t> space() { return std::span(buffer_).subspan(fill_); }
    void commit(std::size_t n) { fill_ += n; }
    // The next complete request (valid until the next call), nothing when more bytes are needed, or an error.
    std::optional<TcpRequest> next(std::optional<FrameError>& error);
    std::size_t buffered() const { return fill_ - start_; }

  private:
    std::array<std::uint8_t, 2 * kMaxTcpAdu> buffer_{};
    std::size_t fill_ = 0;
    std::size_t start_ = 0;
};

// Writes the response ADU into out; returns its length.
std::size_t tcp_response(std::uint16_t transaction, std::uint8_t unit, std::span<const std::uint8_t> pdu,
                         std::span<std::uint8_t, kMaxTcpAdu> out);
std::size_t rtu_response(std::uint8_t slave, std::span<const std::uint8_t> pdu,
                         std::span<std::uint8_t, kMaxRtuAdu> out, bool corrupt_crc = false);
// True when an RTU frame (address, PDU, CRC) carries a correct CRC.
bool rtu_crc_ok(std::span<const std::uint8_t> adu);

}  // namespace hilgate::modbus
