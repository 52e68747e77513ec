#include "drivers/modbus/framing.hpp"

#include <algorithm>
#include <cstring>

namespace hilgate::modbus {

std::uint16_t crc16(std::span<const std::uint8_t> bytes) {
    std::uint16_t crc = 0xFFFF;
    for (const std::uint8_t b : bytes) {
        crc ^= b;
        for (int i = 0; i < 8; ++i)
            crc = (crc & 1u) ? static_cast<std::uint16_t>(crc >> 1 ^ 0xA001u) : crc >> 1;
    }
    return crc;
}

std::optional<TcpRequest> MbapFramer::next(std::optional<FrameError>& error) {
    error.reset();
    if (start_ == fill_) start_ = fill_ = 0;
    if (fill_ - start_ >= kMbapHeader) {
        const std::uint8_t* h = buffer_.data() + start_;
        const std::uint16_t protocol = static_cast<std::uint16_t>(h[2] << 8 | h[3]);
        const std::size_t length = static_cast<std::size_t>(h[4] << 8 | h[5]);  // unit id + PDU
        if (protocol != 0) {
            error = FrameError::bad_protocol_id;
            return std::nullopt;
        }
        if (length < 2 || length > kMaxPdu + 1) {
            error = FrameError::bad_length;
            return std::nullopt;
        }
        const std::size_t total = kMbapHeader - 1 + length;
        if (fill_ - start_ >= total) {
            TcpRequest r{static_cast<std::uint16_t>(h[0] << 8 | h[1]), h[6],
                         std::span<const std::uint8_t>(h + kMbapHeader, length - 1)};
            start_ += total;
            return r;
        }
    }
    // Keep the partial frame at the front so space() always has room for the rest of one ADU.
    if (start_ > 0 && buffer_.size() - fill_ < kMaxTcpAdu) {
        std::memmove(buffer_.data(), buffer_.data() + start_, fill_ - start_);
        fill_ -= start_;
        start_ = 0;
    }
    return std::nullopt;
}

std::size_t tcp_response(std::uint16_t transaction, std::uint8_t unit, std::span<const std::uint8_t> pdu,
                         std::span<std::uint8_t, kMaxTcpAdu> out) {
    const std::size_t n = std::min(pdu.size(), kMaxPdu);
    out[0] = static_cast<std::uint8_t>(transaction >> 8);
    out[1] = static_cast<std::uint8_t>(transaction);
    out[2] = out[3] = 0;
    out[4] = static_cast<std::uint8_t>((n + 1) >> 8);
    out[5] = static_cast<std::uint8_t>(n + 1);
    out[6] = unit;
    std::copy_n(pdu.begin(), n, out.begin() + kMbapHeader);
    return kMbapHeader + n;
}

std::size_t rtu_response(std::uint8_t slave, std::span<const std::uint8_t> pdu,
                         std::span<std::uint8_t, kMaxRtuAdu> out, bool corrupt_crc) {
    const std::size_t n = std::min(pdu.size(), kMaxPdu);
    out[0] = slave;
    std::copy_n(pdu.begin(), n, out.begin() + 1);
    std::uint16_t crc = crc16(std::span<const std::uint8_t>(out.data(), n + 1));
    if (corrupt_crc) crc ^= 0x5A5A;
    out[n + 1] = static_cast<std::uint8_t>(crc);
    out[n + 2] = static_cast<std::uint8_t>(crc >> 8);
    return n + 3;
}

bool rtu_crc_ok(std::span<const std::uint8_t> adu) {
    if (adu.size() < 4) return false;
    const std::uint16_t crc = crc16(adu.first(adu.size() - 2));
    return adu[adu.size() - 2] == static_cast<std::uint8_t>(crc) &&
           adu[adu.size() - 1] == static_cast<std::uint8_t>(crc >> 8);
}

}  // namespace hilgate::modbus
