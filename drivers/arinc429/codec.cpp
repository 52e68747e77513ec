#include "drivers/arinc429/codec.hpp"

#include <cmath>

namespace hilgate::a429 {

namespace {

constexpr std::uint32_t mask(int bits) { return bits >= 32 ? 0xFFFFFFFFu : (1u << bits) - 1u; }

std::optional<double> decode_bcd(Word w, const LabelDef& def) {
    int top = 29;  // ARINC bit of the current digit's MSB
    double digits = 0;
    for (int width : def.digit_bits) {
        const unsigned digit = (w >> (top - width)) & mask(width);  // integer bit index = ARINC bit - 1
        if (digit > 9) return std::nullopt;
        digits = digits * 10 + digit;
        top -= width;
    }
    const double magnitude = digits * def.bcd_resolution;
    return def.ssm[ssm_of(w)] == SsmMeaning::minus ? -magnitude : magnitude;
}

}  // namespace

std::optional<double> decode_value(Word w, const LabelDef& def) {
    switch (def.encoding) {
        case Encoding::bnr: return BnrScale::of(def)(w);
        case Encoding::bcd: return decode_bcd(w, def);
        case Encoding::discrete: return static_cast<double>((w >> 10) & 0x7FFFFu);
    }
    return std::nullopt;
}

Decoded decode(Word w, const LabelDef* def) {
    Decoded d;
    d.word = w;
    d.label = label_of(w);
    d.ssm = ssm_of(w);
    d.parity_ok = parity_ok(w);
    d.def = def;
    if (!def || def->has_sdi) d.sdi = sdi_of(w);
    if (def) {
        d.ssm_meaning = def->ssm[d.ssm];
        d.value = decode_value(w, *def);
    }
    return d;
}

std::string_view to_string(EncodeError e) {
    switch (e) {
        case EncodeError::out_of_range: return "value out of the label's range";
        case EncodeError::bad_sdi: return "SDI must be 0..3, and the label must use bits 9-10 as SDI";
        case EncodeError::bad_ssm: return "SSM must be 0..3 and agree with the sign of a BCD value";
        case EncodeError::not_representable: return "value is not representable (not finite, or not an integer)";
    }
    return "?";
}

tl::expected<Word, EncodeError> encode(const LabelDef& def, double value, unsigned sdi, std::optional<unsigned> ssm) {
    if (!std::isfinite(value)) return tl::unexpected(EncodeError::not_representable);
    if (sdi > 3 || (!def.has_sdi && sdi != 0)) return tl::unexpected(EncodeError::bad_sdi);
    if (ssm && *ssm > 3) return tl::unexpected(EncodeError::bad_ssm);
    const int lsb_index = def.lsb_bit() - 1;
    Word body = 0;  // bits above the label, before SSM and parity
    unsigned code = 0;
    switch (def.encoding) {
        case Encoding::bnr: {
            const double counts = std::nearbyint(value / def.resolution());
            const double limit = std::ldexp(1.0, def.sig_bits);
            if (counts < -limit || counts > limit - 1) return tl::unexpected(EncodeError::out_of_range);
            const auto raw = static_cast<std::uint32_t>(static_cast<std::int32_t>(counts));
            body = (raw & mask(def.sig_bits + 1)) << lsb_index;
            code = ssm.value_or(3);
            break;
        }
        case Encoding::bcd: {
            const double counts = std::nearbyint(std::fabs(value) / def.bcd_resolution);
            if (counts > def.max_value() / def.bcd_resolution + 0.5) return tl::unexpected(EncodeError::out_of_range);
            auto n = static_cast<std::uint64_t>(counts);
            int shift = 0;
            for (auto it = def.digit_bits.rbegin(); it != def.digit_bits.rend(); ++it) {
                body |= static_cast<Word>(n % 10) << (lsb_index + shift);
                n /= 10;
                shift += *it;
            }
            const bool negative = value < 0 && counts > 0;
            const unsigned sign_code = negative ? 3u : 0u;  // 11 = minus, 00 = plus in the default BCD table
            code = ssm.value_or(sign_code);
            if (negative && def.ssm[code] != SsmMeaning::minus) return tl::unexpected(EncodeError::bad_ssm);
            break;
        }
        case Encoding::discrete: {
            if (value < 0 || value > def.max_value() || value != std::floor(value))
                return tl::unexpected(EncodeError::not_representable);
            body = static_cast<Word>(value) << 10;
            code = ssm.value_or(0);
            break;
        }
    }
    const Word word = reverse_bits(def.label) | (def.has_sdi ? (sdi & 0x3u) << 8 : 0u) | body | (code & 0x3u) << 29;
    return with_parity(word);
}

}  // namespace hilgate::a429
