#pragma once
// Text cut to fit a fixed-size slot (a name, a command in a ring's plain-data record), NUL-terminated. No
// allocation: it runs on the frame path.
#include <algorithm>
#include <cstring>
#include <span>
#include <string_view>

namespace hilgate::record {

inline void copy_fixed(std::span<char> to, std::string_view from) {
    const std::size_t n = std::min(from.size(), to.size() - 1);
    if (n > 0) std::memcpy(to.data(), from.data(), n);  // an empty view may have no data() at all (UB for memcpy)
    to[n] = '\0';
}

}  // namespace hilgate::record
