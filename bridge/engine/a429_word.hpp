#pragma once
// The ARINC-429 word an emulated converter or the republisher sends for an SI value: shared by the port and
// the in-process campaign judge, so both quantise alike.
#include <cstdint>
#include <optional>

#include "drivers/arinc429/label_db.hpp"
#include "drivers/units.hpp"

namespace hilgate::engine {

// Empty when the value is out of the label's range; angles on a +-180 deg BNR label wrap (200 -> -160).
std::optional<std::uint32_t> a429_word(const a429::LabelDef& def, const units::Conversion& unit,
                                       double value_si, unsigned sdi, unsigned ssm);

}  // namespace hilgate::engine
