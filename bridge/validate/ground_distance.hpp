#pragma once
// Latitude and longitude errors as a bench engineer reads them: metres on the ground, not 0.000 degrees.
// The scale is WGS-84's (meridian radius M for latitude, N cos(latitude) for longitude) at a latitude.
#include <optional>
#include <string>
#include <string_view>

namespace hilgate::validate {

enum class PositionAxis : unsigned char { none, latitude, longitude };

// "<sensor>.latitude_deg" and "<sensor>.longitude_deg" are positions; anything else is not.
PositionAxis position_axis(std::string_view model);
// The latitude output of the same sensor ("gnss.longitude_deg" -> "gnss.latitude_deg").
std::string latitude_model_of(std::string_view model);
double metres_per_degree(PositionAxis axis, double latitude_deg);

// "3.21 m" for a residual or sigma of a position parameter when the latitude is known; nullopt otherwise.
std::optional<std::string> metres_text(PositionAxis axis, std::optional<double> latitude_deg, double degrees,
                                       int width);

}  // namespace hilgate::validate
