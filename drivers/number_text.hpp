#pragma once
// Numbers in text fields (an instrument's reply, a register expression): the field trimmed of blanks (and of a
// line's CR/LF at its end), an optional '+', then a finite number in plain or scientific notation, nothing after.
#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>

namespace hilgate::text {

inline std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n'))
        s.remove_suffix(1);
    return s;
}

inline std::optional<double> number(std::string_view field) {
    field = trim(field);
    if (field.starts_with('+')) field.remove_prefix(1);
    double v = 0;
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
    if (ec != std::errc{} || end != field.data() + field.size() || !std::isfinite(v)) return std::nullopt;
    return v;
}

}  // namespace hilgate::text
