// Seed 3.4 (Doppler), 3.5 (short-range radio navigation), 3.6 (long-range hyperbolic), 3.7 (radar and
// inter-aircraft navigation).
#include <algorithm>
#include <array>
#include <cmath>

#include "models/sensors/channel.hpp"
#include "models/sensors/factories.hpp"
#include "models/sensors/geometry.hpp"

namespace hilgate::models {
namespace {
using wgs84::kDeg;
constexpr double kRad2Deg = 1.0 / kDeg;

// clang-format off
constexpr std::array kDopplerParams{
    ParamInfo{"ground_speed_time_constant_s", 1.0, "T_V of the ground-speed channel, s"},
    ParamInfo{"ground_speed_bias_percent", 0.2, "constant error of ground speed, percent"},
    ParamInfo{"ground_speed_markov_sigma_mps", 0.15, "slowly varying error of ground speed, m/s"},
    ParamInfo{"ground_speed_markov_tau_s", 300.0, "its correlation time, s"},
    ParamInfo{"ground_speed_noise_percent", 0.1, "fluctuation of ground speed at the output, percent"},
    ParamInfo{"drift_time_constant_s", 1.0, "T_beta of the drift-angle channel, s"},
    ParamInfo{"drift_bias_sigma_deg", 0.2, "constant error of the drift angle, deg"},
    ParamInfo{"drift_markov_sigma_deg", 0.15, "slowly varying error of the drift angle, deg"},
    ParamInfo{"drift_markov_tau_s", 300.0, "its correlation time, s"},
    ParamInfo{"drift_noise_sigma_deg", 0.1, "fluctuation of the drift angle at the output, deg"},
    ParamInfo{"velocity_time_constant_s", 1.0, "time constant of the Vx, Vy, Vz channels, s"},
    ParamInfo{"velocity_bias_percent", 0.2, "constant error of Vx, Vy, Vz, percent"},
    ParamInfo{"velocity_noise_sigma_mps", 0.1, "fluctuation of Vx, Vy, Vz at the output, m/s"},
    ParamInfo{"bias_interval_s", 0.0, "redraw interval of the constant errors, s (0 = once per run)"},
    ParamInfo{"max_roll_deg", 45.0, "beams lose the ground beyond this bank angle: outputs unavailable, deg"},
};

constexpr std::array kShortRangeParams{
    ParamInfo{"beacon_lat_deg", 50.42, "beacon latitude, deg"},
    ParamInfo{"beacon_lon_deg", 30.65, "beacon longitude, deg"},
    ParamInfo{"beacon_height_m", 200.0, "beacon antenna height, m"},
    ParamInfo{"time_constant_s", 2.0, "T_D = T_A of the smoothed form, s"},
    ParamInfo{"pulse_rate_hz", 0.0, "> 0 selects the discrete form, one sample per reply pulse at this rate, Hz"},
    ParamInfo{"range_bias_sigma_m", 120.0, "constant range error, m (total sigma_D ~ 200 m)"},
    ParamInfo{"range_noise_sigma_m", 160.0, "range fluctuation, m"},
    ParamInfo{"azimuth_bias_sigma_deg", 0.09, "constant azimuth error, deg (total sigma_A ~ 0.15 deg)"},
    ParamInfo{"azimuth_noise_sigma_deg", 0.12, "azimuth fluctuation, deg"},
    ParamInfo{"bias_interval_s", 0.0, "redraw interval of the constant errors, s (0 = once per run)"},
    ParamInfo{"max_range_m", 400000.0, "service range (also limited by the radio horizon), m"},
};

constexpr std::array kHyperbolicParams{
    ParamInfo{"station1_lat_deg", 51.5, "master station latitude, deg"},
    ParamInfo{"station1_lon_deg", 24.0, "master station longitude, deg"},
    ParamInfo{"station2_lat_deg", 50.0, "slave station latitude, deg"},
    ParamInfo{"station2_lon_deg", 36.2, "slave station longitude, deg"},
    ParamInfo{"time_constant_s", 5.0, "T_D of the smoothed form, s"},
    ParamInfo{"pulse_rate_hz", 0.0, "> 0 selects the discrete form at this repetition rate, Hz"},
    ParamInfo{"bias_sigma_m", 60.0, "constant error of the range difference (propagation), m"},
    ParamInfo{"bias_interval_s", 0.0, "redraw interval of the constant error, s (0 = once per run)"},
    ParamInfo{"noise_sigma_m", 100.0, "fluctuation of the range difference, m"},
    ParamInfo{"max_range_m", 2000000.0, "ground-wave service range from each station, m"},
};

constexpr std::array kRadarParams{
    ParamInfo{"landmark_lat_deg", 50.30, "landmark latitude, deg"},
    ParamInfo{"landmark_lon_deg", 30.20, "landmark longitude, deg"},
    ParamInfo{"landmark_height_m", 150.0, "landmark height, m"},
    ParamInfo{"time_constant_s", 1.0, "smoothing time constant, s"},
    ParamInfo{"pulse_rate_hz", 0.0, "> 0: discrete form at this scan rate, Hz"},
    ParamInfo{"range_bias_percent", 1.0, "constant range error, percent of range (total ~2 %)"},
    ParamInfo{"range_noise_percent", 1.7, "range fluctuation, percent of range"},
    ParamInfo{"azimuth_bias_sigma_deg", 0.5, "constant azimuth error, deg (total ~1 deg)"},
    ParamInfo{"azimuth_noise_sigma_deg", 0.85, "azimuth fluctuation, deg"},
    ParamInfo{"bias_interval_s", 0.0, "redraw interval of the constant errors, s (0 = once per run)"},
    ParamInfo{"max_range_m", 150000.0, "detection range (also limited by the radio horizon), m"},
};

constexpr std::array kInterAircraftParams{
    ParamInfo{"time_constant_s", 1.0, "smoothing time constant, s"},
    ParamInfo{"pulse_rate_hz", 0.0, "> 0: discrete form at this rate, Hz"},
    ParamInfo{"range_bias_percent", 1.0, "constant slant-range error, percent of range (total ~2 %)"},
    ParamInfo{"range_noise_percent", 1.7, "slant-range fluctuation, percent of range"},
    ParamInfo{"angle_bias_sigma_deg", 0.5, "constant error of the sight angles, deg (total ~1 deg)"},
    ParamInfo{"angle_noise_sigma_deg", 0.85, "fluctuation of the sight angles, deg"},
    ParamInfo{"bias_interval_s", 0.0, "redraw interval of the constant errors, s (0 = once per run)"},
    ParamInfo{"max_range_m", 200000.0, "link range (also limited by the radio horizon), m"},
};
// clang-format on

ChannelDynamics lag(double t) {
    ChannelDynamics d;
    d.kind = LinkKind::first_order;
    d.time_constant_s = t;
    return d;
}

class Doppler final : public ChannelSensor {
  public:
    Doppler(const Params& p, std::uint64_t seed) : max_roll_rad_(param(p, "max_roll_deg") * kDeg) {
        auto with_interval = [&](ChannelErrors e) {
            e.bias_interval_s = param(p, "bias_interval_s");
            return e;
        };
        add_output("ground_speed_mps", "m/s",
                   Channel(with_interval(channel_errors(p, "ground_speed_", "_mps")),
                           lag(param(p, "ground_speed_time_constant_s")), Wrap::none, mix_seed(seed, 1)));
        add_output("drift_angle_deg", "deg",
                   Channel(with_interval(channel_errors(p, "drift_", "_deg")),
                           lag(param(p, "drift_time_constant_s")), Wrap::deg180, mix_seed(seed, 2)));
        const ChannelErrors v = with_interval(channel_errors(p, "velocity_", "_mps"));
        const double tv = param(p, "velocity_time_constant_s");
        add_output("velocity_x_mps", "m/s", Channel(v, lag(tv), Wrap::none, mix_seed(seed, 3)));
        add_output("velocity_y_mps", "m/s", Channel(v, lag(tv), Wrap::none, mix_seed(seed, 4)));
        add_output("velocity_z_mps", "m/s", Channel(v, lag(tv), Wrap::none, mix_seed(seed, 5)));
    }
    void step(const TruthState& s, double dt_s) override {
        channels_[0].step(s.ground_speed_mps, dt_s);
        channels_[1].step(s.drift_angle_rad * kRad2Deg, dt_s);
        // Ground velocity in body axes (x forward, y right, z down).
        const auto v = detail::rotate(s.ned_to_body, {s.v_north_mps, s.v_east_mps, s.v_down_mps});
        channels_[2].step(v[0], dt_s);
        channels_[3].step(v[1], dt_s);
        channels_[4].step(v[2], dt_s);
        const bool ok = std::abs(s.roll_rad) <= max_roll_rad_;
        for (auto& a : available_) a = ok;
    }

  private:
    double max_roll_rad_;
};

// A ranging sensor's two channels (range_m, azimuth_deg): one error set and one dynamic link from the
// parameters; the azimuth wraps as the sensor reports it (a beacon's 0..360, a radar's +-180 off the nose).
class RangeAzimuthSensor : public ChannelSensor {
  protected:
    RangeAzimuthSensor(const Params& p, std::uint64_t seed, Wrap azimuth_wrap) {
        const auto d = lag_or_pulse(param(p, "time_constant_s"), param(p, "pulse_rate_hz"));
        auto errors = [&](std::string_view prefix, std::string_view unit) {
            ChannelErrors e = channel_errors(p, prefix, unit);
            e.bias_interval_s = param(p, "bias_interval_s");
            return e;
        };
        add_output("range_m", "m", Channel(errors("range_", "_m"), d, Wrap::none, mix_seed(seed, 1)));
        add_output("azimuth_deg", "deg",
                   Channel(errors("azimuth_", "_deg"), d, azimuth_wrap, mix_seed(seed, 2)));
    }
};

class ShortRangeNav final : public RangeAzimuthSensor {
  public:
    ShortRangeNav(const Params& p, std::uint64_t seed)
        : RangeAzimuthSensor(p, seed, Wrap::deg360),
          beacon_({param(p, "beacon_lat_deg") * kDeg, param(p, "beacon_lon_deg") * kDeg,
                   param(p, "beacon_height_m")}),
          max_range_m_(param(p, "max_range_m")) {}
    void step(const TruthState& s, double dt_s) override {
        const auto los = detail::sight_from(beacon_, s);
        channels_[0].step(los.range_m, dt_s);
        channels_[1].step(los.azimuth_rad() * kRad2Deg, dt_s);
        const bool ok =
            los.range_m <= std::min(max_range_m_, detail::radio_horizon_m(s.height_above_terrain_m, 10.0));
        available_[0] = available_[1] = ok;
    }

  private:
    detail::Site beacon_;
    double max_range_m_;
};

class HyperbolicNav final : public ChannelSensor {
  public:
    HyperbolicNav(const Params& p, std::uint64_t seed)
        : station1_(unit_vector(param(p, "station1_lat_deg") * kDeg, param(p, "station1_lon_deg") * kDeg)),
          station2_(unit_vector(param(p, "station2_lat_deg") * kDeg, param(p, "station2_lon_deg") * kDeg)),
          max_range_m_(param(p, "max_range_m")) {
        add_output("range_difference_m", "m",
                   Channel(channel_errors(p, "", "_m"),
                           lag_or_pulse(param(p, "time_constant_s"), param(p, "pulse_rate_hz")), Wrap::none,
                           mix_seed(seed, 1)));
    }
    void step(const TruthState& s, double dt_s) override {
        // Ground-wave paths: great-circle distances from each station on the mean sphere, from the chord
        // between unit vectors (the haversine's 2 asin(chord/2) without its four sines).
        const auto& r = s.ecef_to_ned;  // its last row is minus the unit vector up
        const wgs84::Vec3 here{-r[6], -r[7], -r[8]};
        const double d1 = great_circle_m(station1_, here);
        const double d2 = great_circle_m(station2_, here);
        channels_[0].step(d1 - d2, dt_s);
        available_[0] = d1 <= max_range_m_ && d2 <= max_range_m_;
    }

  private:
    static wgs84::Vec3 unit_vector(double lat, double lon) {
        return {std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)};
    }
    static double great_circle_m(const wgs84::Vec3& a, const wgs84::Vec3& b) {
        const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
        return 2.0 * wgs84::kMeanRadius_m *
               std::asin(std::min(1.0, 0.5 * std::sqrt(dx * dx + dy * dy + dz * dz)));
    }
    wgs84::Vec3 station1_, station2_;
    double max_range_m_;
};

class Radar final : public RangeAzimuthSensor {
  public:
    Radar(const Params& p, std::uint64_t seed)
        : RangeAzimuthSensor(p, seed, Wrap::deg180),
          landmark_({param(p, "landmark_lat_deg") * kDeg, param(p, "landmark_lon_deg") * kDeg,
                     param(p, "landmark_height_m")}),
          max_range_m_(param(p, "max_range_m")) {}
    void step(const TruthState& s, double dt_s) override {
        const auto los = detail::sight_to(s, landmark_.ecef);
        channels_[0].step(los.range_m, dt_s);
        channels_[1].step(wgs84::wrap_pi(los.azimuth_rad() - s.heading_rad) * kRad2Deg, dt_s);
        const bool ok =
            los.range_m <= std::min(max_range_m_, detail::radio_horizon_m(s.height_above_terrain_m, 0.0));
        available_[0] = available_[1] = ok;
    }

  private:
    detail::Site landmark_;
    double max_range_m_;
};

class InterAircraft final : public ChannelSensor {
  public:
    InterAircraft(const Params& p, std::uint64_t seed) : max_range_m_(param(p, "max_range_m")) {
        const auto d = lag_or_pulse(param(p, "time_constant_s"), param(p, "pulse_rate_hz"));
        auto errors = [&](std::string_view prefix, std::string_view unit) {
            ChannelErrors e = channel_errors(p, prefix, unit);
            e.bias_interval_s = param(p, "bias_interval_s");
            return e;
        };
        add_output("slant_range_m", "m", Channel(errors("range_", "_m"), d, Wrap::none, mix_seed(seed, 1)));
        add_output("sight_course_angle_deg", "deg",
                   Channel(errors("angle_", "_deg"), d, Wrap::deg180, mix_seed(seed, 2)));
        add_output("sight_elevation_deg", "deg",
                   Channel(errors("angle_", "_deg"), d, Wrap::none, mix_seed(seed, 3)));
    }
    void step(const TruthState& s, double dt_s) override {
        const auto los = detail::sight_to(
            s, wgs84::ecef_from_geodetic({s.other_lat_rad, s.other_lon_rad, s.other_height_m}));
        channels_[0].step(los.range_m, dt_s);
        channels_[1].step(wgs84::wrap_pi(los.azimuth_rad() - s.heading_rad) * kRad2Deg, dt_s);
        channels_[2].step(los.elevation_rad() * kRad2Deg, dt_s);
        const bool ok =
            los.range_m <=
            std::min(max_range_m_, detail::radio_horizon_m(s.height_above_terrain_m, s.other_height_m));
        for (auto& a : available_) a = ok;
    }

  private:
    double max_range_m_;
};

template <class Model>
std::unique_ptr<SensorModel> make(const Params& p, std::uint64_t seed) {
    return std::make_unique<Model>(p, seed);
}

}  // namespace

namespace detail {
const SensorTypeInfo& doppler_type() {
    static const SensorTypeInfo info{
        "doppler",
        "Doppler ground-speed and drift-angle meter (3.4): first-order channels, slow errors + noise",
        kDopplerParams, make<Doppler>};
    return info;
}
const SensorTypeInfo& short_range_nav_type() {
    static const SensorTypeInfo info{
        "short_range_nav",
        "short-range radio navigation (3.5): range and azimuth from a beacon, smoothed or per pulse",
        kShortRangeParams, make<ShortRangeNav>};
    return info;
}
const SensorTypeInfo& hyperbolic_nav_type() {
    static const SensorTypeInfo info{
        "hyperbolic_nav", "long-range hyperbolic radio navigation (3.6): range difference to a station pair",
        kHyperbolicParams, make<HyperbolicNav>};
    return info;
}
const SensorTypeInfo& radar_type() {
    static const SensorTypeInfo info{
        "radar", "airborne radar (3.7): range and azimuth (from the aircraft's axis) to a ground landmark",
        kRadarParams, make<Radar>};
    return info;
}
const SensorTypeInfo& inter_aircraft_type() {
    static const SensorTypeInfo info{
        "inter_aircraft", "inter-aircraft navigation (3.7): slant range, course angle and elevation of sight",
        kInterAircraftParams, make<InterAircraft>};
    return info;
}
}  // namespace detail

}  // namespace hilgate::models
