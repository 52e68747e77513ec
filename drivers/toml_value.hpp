#pragma once
// A TOML node's value as T, the one way every file reader here takes one: an integer only from an integer
// (toml++'s value<std::int64_t>() casts a float to an integer unchecked, undefined behaviour for 1e111: the
// label-file fuzzer found it), a double from an integer or a float (5 is a fine double), anything else as
// exactly that type.
#include <cstdint>
#include <optional>
#include <toml++/toml.h>
#include <type_traits>

namespace hilgate {

template <class T>
std::optional<T> toml_value(const toml::node& node) {
    if constexpr (std::is_same_v<T, double>) {
        if (auto i = node.value_exact<std::int64_t>()) return static_cast<double>(*i);
    }
    return node.value_exact<T>();
}

}  // namespace hilgate
