// Fuzzes the record's frame-block decoder (a RUN.db is a file a user may hand over damaged): any bytes either
// decode or are refused, never read out of bounds; the frames decoded pack back into the same bytes.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "bridge/record/frame_block.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::vector<std::uint8_t> again;
    const bool whole = hilgate::record::for_each_frame(
        std::span(data, size),
        [&](const hilgate::engine::FrameRecord& f) { hilgate::record::append_frame(again, f); });
    if (again.size() > size || (!again.empty() && std::memcmp(again.data(), data, again.size()) != 0)) __builtin_trap();
    if (whole && again.size() != size) __builtin_trap();
    return 0;
}
