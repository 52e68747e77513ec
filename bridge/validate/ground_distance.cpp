#include "bridge/validate/ground_distance.hpp"

#include <fmt/format.h>
#include <cmath>
#include <numbers>

namespace hilgate::validate {

namespace {
constexpr std::string_view kLatitude = ".latitude_deg", kLongitude = ".longitude_deg";
constexpr double kA = 6378137.0, kE2 = 6.69437999014e-3;  // WGS-84 semi-major axis, first eccentricity^2
}  // namespace

PositionAxis position_axis(std::string_view model) {
    if (model.ends_with(kLatitude)) return PositionAxis::latitude;
    if (model.ends_with(kLongitude)) return PositionAxis::longitude;
    return PositionAxis::none;
}

std::string latitude_model_of(std::string_view model) {
    const auto dot = model.rfind('.');
    return std::string(model.substr(0, dot == std::string_view::npos ? 0 : dot)) + std::string(kLatitude);
}

double metres_per_degree(PositionAxis axis, double latitude_deg) {
    const double phi = latitude_deg * std::numbers::pi / 180.0, s = std::sin(phi);
    const double w = 1.0 - kE2 * s * s;
    const double per_rad = axis == PositionAxis::latitude    ? kA * (1.0 - kE2) / (w * std::sqrt(w))
                           : axis == PositionAxis::longitude ? kA / std::sqrt(w) * std::cos(phi)
                                                             : 0.0;
    return per_rad * std::numbers::pi / 180.0;
}

std::optional<std::string> metres_text(PositionAxis axis, std::optional<double> latitude_deg, double degrees,
                                       int width) {
    if (axis == PositionAxis::none || !latitude_deg || !std::isfinite(*latitude_deg)) return std::nullopt;
    return fmt::format("{:>{}.2f} m", degrees * metres_per_degree(axis, *latitude_deg),
                       width > 2 ? width - 2 : 0);
}

}  // namespace hilgate::validate
