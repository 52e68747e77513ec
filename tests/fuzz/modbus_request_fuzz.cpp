// Fuzzes request handling as the TCP server runs it: bytes cut into MBAP frames, each PDU served from a small
// register image. No input may overrun, and every response must be a well-formed reply or exception.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "drivers/modbus/framing.hpp"
#include "drivers/modbus/request.hpp"

using namespace hilgate::modbus;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static RegisterImage image = [] {
        std::vector<MapEntry> map(3);
        map[0].table = Table::holding, map[0].address = 10, map[0].type = ValueType::f64;
        map[1].table = Table::coil, map[1].address = 3, map[1].type = ValueType::boolean;
        map[2].table = Table::input, map[2].address = 0, map[2].type = ValueType::u32;
        return image_for(map, 20);
    }();
    MbapFramer framer;
    PduBuffer out{};
    std::array<std::uint8_t, kMaxTcpAdu> adu{};
    std::size_t offset = 0;
    while (offset < size) {
        auto space = framer.space();
        const std::size_t n = std::min(space.size(), size - offset);
        std::copy_n(data + offset, n, space.begin());
        framer.commit(n);
        offset += n;
        std::optional<FrameError> error;
        while (auto request = framer.next(error)) {
            const Reply r = handle_request(request->pdu, image, out);
            if (r.length > kMaxPdu || (request->pdu.size() > 0 && r.length == 0)) __builtin_trap();
            if (r.is_exception && (r.length != 2 || (out[0] & 0x80) == 0)) __builtin_trap();
            tcp_response(request->transaction, request->unit, std::span(out).first(r.length), adu);
        }
        if (error || framer.space().empty()) return 0;
    }
    return 0;
}
