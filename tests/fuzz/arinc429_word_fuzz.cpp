// Fuzzes the word decoder and encoder through the built-in label database: every 4 bytes are one word.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "drivers/arinc429/codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace hilgate::a429;
    static const LabelDb::View view = LabelDb::builtin().view();
    for (std::size_t i = 0; i + 4 <= size; i += 4) {
        Word w;
        std::memcpy(&w, data + i, 4);
        const Decoded d = decode(w, view[label_of(w)]);
        if (d.label != label_of(w)) __builtin_trap();
        if (!d.def || !d.value) continue;
        // A decoded value re-encodes to the same data field (BNR and BCD are exact at their resolution).
        const auto again = encode(*d.def, *d.value, d.sdi.value_or(0), d.ssm);
        // Pad bits below the LSB carry nothing and re-encode as zeros.
        const int first_data = d.def->has_sdi ? 10 : 8;
        const Word pad = ((1u << (d.def->lsb_bit() - 1)) - 1u) & ~((1u << first_data) - 1u);
        if (d.def->encoding != Encoding::discrete && !(d.def->encoding == Encoding::bcd && *d.value == 0)) {
            if (!again || ((*again ^ w) & 0x7FFFFFFFu & ~pad) != 0) __builtin_trap();
        }
    }
    return 0;
}
