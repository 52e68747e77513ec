// Fuzzes the DBC importer, then decodes a frame of the input's bytes with every message it produced.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "drivers/can/dbc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto map = hilgate::can::parse_dbc(std::string_view(reinterpret_cast<const char*>(data), size));
    if (!map) return 0;
    hilgate::can::CanFrame f;
    f.len = 8;
    for (std::size_t i = 0; i < 8 && i < size; ++i) f.data[i] = data[i];
    std::vector<hilgate::can::SignalValue> out;
    for (const auto& m : map->messages) {
        out.resize(m.signals.size());
        hilgate::can::decode_message(m, f, out);
    }
    return 0;
}
