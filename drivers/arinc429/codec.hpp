#pragma once
// Decode a word to engineering units through its label definition, and encode a value back. Pure functions;
// errors are values.
#include <optional>
#include <string>
#include <tl/expected.hpp>

#include "drivers/arinc429/label_db.hpp"

namespace hilgate::a429 {

struct Decoded {
    Word word = 0;  // wire order
    std::uint8_t label = 0;
    std::optional<unsigned> sdi;  // empty when the label carries data in bits 9-10
    unsigned ssm = 0;
    std::optional<SsmMeaning> ssm_meaning;  // empty for an unknown label
    bool parity_ok = false;
    const LabelDef* def = nullptr;  // null for an unknown label
    std::optional<double> value;    // empty for an unknown label or an invalid BCD digit
};

// The engineering value of a word under `def` (no SSM check); empty if a BCD digit is above 9.
std::optional<double> decode_value(Word w, const LabelDef& def);
Decoded decode(Word w, const LabelDef* def);

enum class EncodeError : std::uint8_t { out_of_range, bad_sdi, bad_ssm, not_representable };
std::string_view to_string(EncodeError e);

// BNR rounds to the nearest LSB; a value outside [min_value, max_value] is an error, never a wrap. A negative
// BCD value needs the "minus" SSM, which is chosen when `ssm` is empty. Discrete: `value` is the field of
// bits 11-29 as an unsigned integer.
tl::expected<Word, EncodeError> encode(const LabelDef& def, double value, unsigned sdi = 0,
                                       std::optional<unsigned> ssm = std::nullopt);

// Fast path: the data bits of a BNR word scaled to engineering units, precomputed per label.
struct BnrScale {
    int shift = 0;  // left shift that puts the sign bit at bit 31, and right shift that brings the LSB to bit 0
    int right = 0;
    double resolution = 0;
    static BnrScale of(const LabelDef& def) {
        const int lsb_index = def.lsb_bit() - 1;  // integer bit of the LSB
        return BnrScale{3, 3 + lsb_index, def.resolution()};
    }
    double operator()(Word w) const {
        return static_cast<double>(static_cast<std::int32_t>(w << shift) >> right) * resolution;
    }
};

}  // namespace hilgate::a429
