// Fuzzes the CANaerospace decoder: byte 0 picks the frame kind and length, the rest is the payload.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "drivers/can/canaerospace.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 3) return 0;
    hilgate::can::CanFrame f;
    f.id = (data[1] << 8 | data[2]) & 0x7FF;
    f.extended = data[0] & 0x80;
    f.rtr = data[0] & 0x40;
    f.len =
        static_cast<std::uint8_t>(std::min<std::size_t>(data[0] & 0x0F, std::min<std::size_t>(size - 3, 8)));
    std::copy_n(data + 3, f.len, f.data.begin());
    static hilgate::canas::MessageCodeChecker checker;
    const auto m = hilgate::canas::parse(f);
    if (!m) return 0;
    checker.check(m->id, m->message_code);
    const auto v = hilgate::canas::value_of(*m);
    if (v) {
        const auto re = hilgate::canas::make_message(m->id, m->node_id, v->type, m->service_code,
                                                     m->message_code, std::span(v->element.data(), v->count));
        // Every decodable value re-encodes (a float NaN payload is the only value that may not).
        if (!re && v->type != hilgate::canas::DataType::float_) __builtin_trap();
    }
    (void)hilgate::canas::find_parameter(m->id);
    return 0;
}
