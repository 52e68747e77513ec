#pragma once
// Bus units at the edge, SI inside (angles stay in degrees, as in the CSV contract). One table converts.
#include <optional>
#include <string_view>

namespace hilgate::units {

struct Conversion {
    double scale = 1.0;   // si = bus * scale + offset
    double offset = 0.0;
    std::string_view si_unit;
    double to_si(double bus) const { return bus * scale + offset; }
    double from_si(double si) const { return (si - offset) / scale; }
};

// The conversion from a bus unit ("ft", "kt", "ft/min", "NM", "degC", ...) to SI; empty for an unknown unit.
constexpr std::optional<Conversion> to_si(std::string_view unit) {
    struct Row {
        std::string_view unit;
        Conversion c;
    };
    constexpr Row kTable[] = {
        {"m", {1.0, 0.0, "m"}},
        {"ft", {0.3048, 0.0, "m"}},
        {"NM", {1852.0, 0.0, "m"}},
        {"km", {1000.0, 0.0, "m"}},
        {"m/s", {1.0, 0.0, "m/s"}},
        {"kt", {1852.0 / 3600.0, 0.0, "m/s"}},
        {"km/h", {1.0 / 3.6, 0.0, "m/s"}},
        {"ft/min", {0.3048 / 60.0, 0.0, "m/s"}},
        {"deg", {1.0, 0.0, "deg"}},
        {"deg/s", {1.0, 0.0, "deg/s"}},
        {"rad", {57.29577951308232, 0.0, "deg"}},
        {"g", {9.80665, 0.0, "m/s2"}},
        {"m/s2", {1.0, 0.0, "m/s2"}},
        {"degC", {1.0, 273.15, "K"}},
        {"K", {1.0, 0.0, "K"}},
        {"hPa", {100.0, 0.0, "Pa"}},
        {"mbar", {100.0, 0.0, "Pa"}},
        {"mbar/s", {100.0, 0.0, "Pa/s"}},
        {"kt/min", {1852.0 / 3600.0 / 60.0, 0.0, "m/s2"}},
        {"Pa", {1.0, 0.0, "Pa"}},
        {"inHg", {3386.389, 0.0, "Pa"}},
        {"Mach", {1.0, 0.0, ""}},
        {"mMach", {0.001, 0.0, ""}},
        {"DDM", {1.0, 0.0, "DDM"}},
        {"", {1.0, 0.0, ""}},
    };
    for (const auto& row : kTable)
        if (row.unit == unit) return row.c;
    return std::nullopt;
}

}  // namespace hilgate::units
