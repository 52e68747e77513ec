#include "drivers/arinc429/framer.hpp"

#include <array>

#include "drivers/arinc429/framer_ascii.hpp"
#include "drivers/arinc429/framer_cobs.hpp"
#include "drivers/arinc429/framer_raw.hpp"
#include "drivers/arinc429/framer_sync7.hpp"

namespace hilgate::a429 {

namespace {
constexpr std::array<std::string_view, 5> kNames{"cobs", "sync7", "ascii", "raw-le", "raw-be"};
}

std::span<const std::string_view> framer_names() {
    return kNames;
}

tl::expected<std::unique_ptr<Framer>, std::string> make_framer(std::string_view name, FramerOptions options) {
    if (name == "cobs") return std::make_unique<CobsTimestampFramer>(options);
    if (name == "sync7") return std::make_unique<Sync7Framer>(options);
    if (name == "ascii") return std::make_unique<AsciiLineFramer>(options);
    if (name == "raw-le" || name == "raw-be") {
        options.byte_order = name == "raw-le" ? ByteOrder::little : ByteOrder::big;
        return std::make_unique<RawWordFramer>(options);
    }
    std::string known;
    for (const auto n : kNames) known += (known.empty() ? "" : ", ") + std::string(n);
    return tl::unexpected("unknown framing '" + std::string(name) + "' (one of: " + known + ")");
}

std::optional<LabelOrder> parse_label_order(std::string_view text) {
    if (text == "wire") return LabelOrder::wire;
    if (text == "readable") return LabelOrder::readable;
    return std::nullopt;
}

}  // namespace hilgate::a429
