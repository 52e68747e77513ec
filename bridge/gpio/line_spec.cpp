#include "bridge/gpio/line_spec.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <utility>

namespace hilgate::gpio {

namespace {

std::string quoted(std::string_view text) {
    return "'" + std::string(text) + "'";
}

template <typename T, std::size_t N>
Parsed<T> lookup(std::string_view text, const std::array<std::pair<std::string_view, T>, N>& table,
                 std::string_view what) {
    std::string names;
    for (const auto& [name, value] : table) {
        if (name == text) return value;
        names += (names.empty() ? "" : ", ") + std::string(name);
    }
    return tl::unexpected("unknown " + std::string(what) + " " + quoted(text) + " (one of: " + names + ")");
}

}  // namespace

Parsed<LineRef> parse_line_ref(std::string_view text) {
    // Split at the last ':' so a path-like chip may carry its own.
    const auto colon = text.rfind(':');
    if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size())
        return tl::unexpected("line " + quoted(text) +
                              " must be CHIP:LINE (e.g. gpiochip0:17 or gpiochip0:WOW)");
    return LineRef{std::string(text.substr(0, colon)), std::string(text.substr(colon + 1))};
}

Parsed<int> parse_line_value(std::string_view text) {
    static constexpr std::array<std::pair<std::string_view, int>, 6> kValues{
        {{"0", 0}, {"1", 1}, {"off", 0}, {"on", 1}, {"inactive", 0}, {"active", 1}}};
    return lookup(text, kValues, "line value");
}

Parsed<LineAssignment> parse_assignment(std::string_view text) {
    const auto eq = text.find('=');
    if (eq == std::string_view::npos || eq == 0)
        return tl::unexpected("expected LINE=VALUE, got " + quoted(text));
    auto value = parse_line_value(text.substr(eq + 1));
    if (!value) return tl::unexpected(value.error());
    return LineAssignment{std::string(text.substr(0, eq)), *value};
}

Parsed<Edge> parse_edge(std::string_view text) {
    static constexpr std::array<std::pair<std::string_view, Edge>, 4> kEdges{
        {{"none", Edge::none}, {"rising", Edge::rising}, {"falling", Edge::falling}, {"both", Edge::both}}};
    return lookup(text, kEdges, "edge");
}

Parsed<Bias> parse_bias(std::string_view text) {
    static constexpr std::array<std::pair<std::string_view, Bias>, 4> kBias{{{"as-is", Bias::as_is},
                                                                             {"disable", Bias::disable},
                                                                             {"pull-up", Bias::pull_up},
                                                                             {"pull-down", Bias::pull_down}}};
    return lookup(text, kBias, "bias");
}

Parsed<Drive> parse_drive(std::string_view text) {
    static constexpr std::array<std::pair<std::string_view, Drive>, 3> kDrive{
        {{"push-pull", Drive::push_pull},
         {"open-drain", Drive::open_drain},
         {"open-source", Drive::open_source}}};
    return lookup(text, kDrive, "drive");
}

Parsed<std::chrono::nanoseconds> parse_duration(std::string_view text, std::chrono::nanoseconds bare_unit) {
    double number = 0;
    const auto* end = text.data() + text.size();
    auto [ptr, ec] = std::from_chars(text.data(), end, number);
    if (text.empty() || ec != std::errc{} || !std::isfinite(number) || number < 0)
        return tl::unexpected("bad duration " + quoted(text) + " (e.g. 5ms, 0.2s, 500us)");
    const std::string_view unit(ptr, static_cast<std::size_t>(end - ptr));
    static constexpr std::array<std::pair<std::string_view, double>, 4> kUnits{
        {{"ns", 1.0}, {"us", 1e3}, {"ms", 1e6}, {"s", 1e9}}};
    double scale_ns = static_cast<double>(bare_unit.count());
    if (!unit.empty()) {
        auto found = lookup(unit, kUnits, "duration unit");
        if (!found) return tl::unexpected("bad duration " + quoted(text) + ": " + found.error());
        scale_ns = *found;
    }
    const double ns = number * scale_ns;
    if (ns > 9.2e18) return tl::unexpected("duration " + quoted(text) + " is too long");
    return std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(ns)));
}

}  // namespace hilgate::gpio
