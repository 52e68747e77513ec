// Fuzzes the ascii framer through the shared framer fuzz body.
#include "tests/fuzz/framer_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return fuzz_framer("ascii", data, size);
}
