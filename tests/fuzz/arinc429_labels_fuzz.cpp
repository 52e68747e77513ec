// Fuzzes the label-database parser: any text either parses or gives a file:line error, never a crash.
#include <cstdint>
#include <string_view>

#include "drivers/arinc429/codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace hilgate::a429;
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto db = LabelDb::parse(text, "fuzz.toml");
    if (!db) return 0;
    for (const auto& def : db->entries()) {
        // Every accepted definition must encode its own extremes.
        if (def.encoding == Encoding::bnr) {
            if (!encode(def, def.max_value()) || !encode(def, def.min_value())) __builtin_trap();
        }
    }
    return 0;
}
