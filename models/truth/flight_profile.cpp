#include "models/truth/flight_profile.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "models/truth/atmosphere.hpp"

namespace hilgate::models {
namespace {
using wgs84::kDeg;
constexpr double kG = 9.80665;
constexpr double kNodeStep_s = 1.0;
constexpr double kDiff_s = 1e-3;

// Quintic smoothstep S(x) = 10x^3 - 15x^4 + 6x^5, its derivative and its integral from 0.
double s5(double x) { return x * x * x * (10.0 + x * (-15.0 + 6.0 * x)); }
double s5_rate(double x) { return 30.0 * x * x * (1.0 - x) * (1.0 - x); }
double s5_integral(double x) { return x * x * x * x * (2.5 + x * (-3.0 + x)); }

bool on_ground(SegmentKind k) { return k == SegmentKind::taxi || k == SegmentKind::takeoff_roll; }
}  // namespace

std::string_view to_string(SegmentKind kind) {
    switch (kind) {
        case SegmentKind::taxi: return "taxi";
        case SegmentKind::takeoff_roll: return "takeoff_roll";
        case SegmentKind::climb: return "climb";
        case SegmentKind::level_turn: return "level_turn";
        case SegmentKind::cruise: return "cruise";
        case SegmentKind::descent: return "descent";
        case SegmentKind::approach: return "approach";
    }
    return "?";
}

bool parse_segment_kind(std::string_view text, SegmentKind& kind) {
    for (auto k : {SegmentKind::taxi, SegmentKind::takeoff_roll, SegmentKind::climb, SegmentKind::level_turn,
                   SegmentKind::cruise, SegmentKind::descent, SegmentKind::approach})
        if (to_string(k) == text) {
            kind = k;
            return true;
        }
    return false;
}

Segment level_turn(double heading_change_deg, double bank_deg, double speed_mps, double transition_s) {
    const double rate_degps = kG * std::tan(bank_deg * kDeg) / speed_mps / kDeg;
    Segment s;
    s.kind = SegmentKind::level_turn;
    s.speed_mps = speed_mps;
    s.turn_rate_degps = heading_change_deg >= 0 ? rate_degps : -rate_degps;
    s.duration_s = std::abs(heading_change_deg) / rate_degps;
    s.transition_s = transition_s;
    return s;
}

std::vector<Segment> FlightProfile::demo_segments() {
    return {
        {SegmentKind::taxi, 60.0, 8.0, 0.0, 0.0, 10.0},
        {SegmentKind::takeoff_roll, 35.0, 80.0, 0.0, 0.0, 35.0},
        {SegmentKind::climb, 150.0, 120.0, 10.0, 0.0, 20.0},
        level_turn(90.0, 25.0, 120.0),
        {SegmentKind::cruise, 150.0, 150.0, 0.0, 0.0, 8.0},
        level_turn(-180.0, 30.0, 150.0),
        {SegmentKind::descent, 120.0, 110.0, -8.0, 0.0, 8.0},
        {SegmentKind::approach, 90.0, 70.0, -3.0, 0.0, 15.0},
    };
}

FlightProfile FlightProfile::demo() { return FlightProfile(ProfileSettings{}, demo_segments()); }

void FlightProfile::build_channel(Channel& c, double initial, double (*pick)(const Segment&)) {
    double value = initial;
    double integral = 0.0;
    for (std::size_t i = 0; i < segments_.size(); ++i) {
        const double target = pick(segments_[i]);
        c.start_value.push_back(value);
        c.target.push_back(target);
        c.integral_at_start.push_back(integral);
        const double tr = transitions_[i];
        const double d = segments_[i].duration_s;
        integral += value * tr + (target - value) * tr * 0.5 + target * (d - tr);
        value = target;
    }
}

FlightProfile::FlightProfile(ProfileSettings settings, std::vector<Segment> segments)
    : settings_(settings), segments_(std::move(segments)) {
    if (segments_.empty()) throw std::invalid_argument("a flight profile needs at least one segment");
    double t = 0.0;
    for (const auto& s : segments_) {
        if (!(s.duration_s > 0.0)) throw std::invalid_argument("segment duration_s must be > 0");
        if (s.transition_s < 0.0) throw std::invalid_argument("segment transition_s must be >= 0");
        starts_.push_back(t);
        transitions_.push_back(std::min(s.transition_s, s.duration_s));
        t += s.duration_s;
    }
    duration_s_ = t;
    // Past the last segment the aircraft levels off and flies straight on at its last speed.
    segments_.push_back({SegmentKind::cruise, 1e9, segments_.back().speed_mps, 0.0, 0.0, 10.0});
    starts_.push_back(t);
    transitions_.push_back(10.0);
    build_channel(speed_, 0.0, [](const Segment& s) { return s.speed_mps; });
    build_channel(vertical_, 0.0, [](const Segment& s) { return s.vertical_speed_mps; });
    build_channel(turn_, 0.0, [](const Segment& s) { return s.turn_rate_degps * kDeg; });
    build_channel(airborne_, on_ground(segments_[0].kind) ? 0.0 : 1.0,
                  [](const Segment& s) { return on_ground(s.kind) ? 0.0 : 1.0; });
    segments_.pop_back();  // the hold segment lives on in the channels only
    const double to = (settings_.wind_from_deg + 180.0) * kDeg;
    wind_n_ = std::cos(to);
    wind_e_ = std::sin(to);
    origin_ = {settings_.start_lat_deg * kDeg, settings_.start_lon_deg * kDeg, settings_.field_elevation_m};
    north_scale_ = wgs84::meridian_radius_m(origin_.lat_rad);
    east_scale_ = wgs84::prime_vertical_radius_m(origin_.lat_rad) * std::cos(origin_.lat_rad);
    nodes_.push_back({origin_.lat_rad, origin_.lon_rad});
}

std::size_t FlightProfile::segment_at(double t_s) const {
    auto it = std::upper_bound(starts_.begin(), starts_.end(), t_s);
    return it == starts_.begin() ? 0 : static_cast<std::size_t>(it - starts_.begin()) - 1;
}

FlightProfile::Command FlightProfile::command(const Channel& c, std::size_t i, double tau) const {
    const double v0 = c.start_value[i], v1 = c.target[i], tr = transitions_[i];
    if (tau < tr && tr > 0.0) {
        const double x = tau / tr;
        return {v0 + (v1 - v0) * s5(x), (v1 - v0) * s5_rate(x) / tr,
                c.integral_at_start[i] + v0 * tau + (v1 - v0) * tr * s5_integral(x)};
    }
    return {v1, 0.0, c.integral_at_start[i] + v0 * tr + (v1 - v0) * tr * 0.5 + v1 * (tau - tr)};
}

double FlightProfile::height_at(double t_s) const {
    const std::size_t i = segment_at(t_s);
    return settings_.field_elevation_m + command(vertical_, i, t_s - starts_[i]).integral;
}

void FlightProfile::horizontal_velocity(double t_s, double& v_n, double& v_e) const {
    const std::size_t i = segment_at(t_s);
    const double tau = t_s - starts_[i];
    const double v = command(speed_, i, tau).value;
    const double psi = settings_.start_heading_deg * kDeg + command(turn_, i, tau).integral;
    const double air = command(airborne_, i, tau).value;
    const double h = settings_.field_elevation_m + command(vertical_, i, tau).integral;
    const double w = air * (settings_.wind_speed_mps +
                            settings_.wind_shear_mps_per_km * std::max(0.0, h - settings_.field_elevation_m) / 1e3);
    v_n = v * std::cos(psi) + w * wind_n_;
    v_e = v * std::sin(psi) + w * wind_e_;
}

// Simpson's rule on the velocity over [t0, t1] (<= 1 s), radii from the start of the interval.
FlightProfile::Node FlightProfile::advance(const Node& from, double t0, double t1) const {
    double n0, e0, nm, em, n1, e1;
    horizontal_velocity(t0, n0, e0);
    horizontal_velocity(0.5 * (t0 + t1), nm, em);
    horizontal_velocity(t1, n1, e1);
    const double dt = t1 - t0;
    const double dn = dt / 6.0 * (n0 + 4.0 * nm + n1);
    const double de = dt / 6.0 * (e0 + 4.0 * em + e1);
    const double h = height_at(t0);
    const double m = wgs84::meridian_radius_m(from.lat_rad) + h;
    const double n = (wgs84::prime_vertical_radius_m(from.lat_rad) + h) * std::cos(from.lat_rad);
    return {from.lat_rad + dn / m, from.lon_rad + de / n};
}

void FlightProfile::attitude(double t_s, double& heading, double& pitch, double& roll) const {
    const std::size_t i = segment_at(t_s);
    const double tau = t_s - starts_[i];
    const double v = command(speed_, i, tau).value;
    const auto turn = command(turn_, i, tau);
    const double air = command(airborne_, i, tau).value;
    const double vs = command(vertical_, i, tau).value;
    heading = settings_.start_heading_deg * kDeg + turn.integral;
    const double v_safe = std::max(v, 1.0);
    const double aoa = std::min(settings_.reference_aoa_deg * std::pow(settings_.reference_aoa_speed_mps / v_safe, 2.0),
                                12.0) * kDeg;
    pitch = std::atan2(vs, v_safe) + air * aoa;
    roll = air * std::atan(v * turn.value / kG);
}

double FlightProfile::terrain_height_m(double lat_rad, double lon_rad) const {
    const double north = (lat_rad - origin_.lat_rad) * north_scale_;
    const double east = (lon_rad - origin_.lon_rad) * east_scale_;
    const double d = std::hypot(north, east);
    const double fade = s5(std::clamp((d - 2000.0) / 4000.0, 0.0, 1.0));
    const double k = 2.0 * wgs84::kPi / settings_.terrain_wavelength_m;
    const double hills = 0.6 * std::sin(k * north + 0.3) + 0.4 * std::sin(0.7 * k * east + 1.1);
    return settings_.field_elevation_m + settings_.terrain_amplitude_m * fade * hills;
}

TruthState FlightProfile::at(double t_s) {
    t_s = std::max(0.0, t_s);
    const auto k = static_cast<std::size_t>(std::floor(t_s / kNodeStep_s));
    while (nodes_.size() <= k) {
        const double t0 = static_cast<double>(nodes_.size() - 1) * kNodeStep_s;
        nodes_.push_back(advance(nodes_.back(), t0, t0 + kNodeStep_s));
    }
    const double tk = static_cast<double>(k) * kNodeStep_s;
    const Node pos = t_s > tk ? advance(nodes_[k], tk, t_s) : nodes_[k];

    TruthState s;
    s.t_s = t_s;
    s.utc_s = settings_.start_utc_s + t_s;
    s.lat_rad = pos.lat_rad;
    s.lon_rad = pos.lon_rad;
    s.height_m = height_at(t_s);
    horizontal_velocity(t_s, s.v_north_mps, s.v_east_mps);
    const std::size_t i = segment_at(t_s);
    const auto vs = command(vertical_, i, t_s - starts_[i]);
    s.v_down_mps = -vs.value;
    s.a_down_mps2 = -vs.rate;

    // Accelerations and body rates by central differences of the analytic commands.
    double np, ep, nm, em;
    horizontal_velocity(t_s + kDiff_s, np, ep);
    horizontal_velocity(std::max(0.0, t_s - kDiff_s), nm, em);
    const double span = t_s + kDiff_s - std::max(0.0, t_s - kDiff_s);
    s.a_north_mps2 = (np - nm) / span;
    s.a_east_mps2 = (ep - em) / span;
    double hp, tp, rp, hm, tm, rm;
    attitude(t_s, s.heading_rad, s.pitch_rad, s.roll_rad);
    attitude(t_s + kDiff_s, hp, tp, rp);
    attitude(std::max(0.0, t_s - kDiff_s), hm, tm, rm);
    const double psi_dot = (hp - hm) / span, theta_dot = (tp - tm) / span, phi_dot = (rp - rm) / span;
    s.heading_rate_radps = psi_dot;
    const double st = std::sin(s.pitch_rad), ct = std::cos(s.pitch_rad);
    const double sr = std::sin(s.roll_rad), cr = std::cos(s.roll_rad);
    s.roll_rate_radps = phi_dot - psi_dot * st;
    s.pitch_rate_radps = theta_dot * cr + psi_dot * ct * sr;
    s.yaw_rate_radps = -theta_dot * sr + psi_dot * ct * cr;
    s.heading_rad = wgs84::wrap_two_pi(s.heading_rad);

    const double air = command(airborne_, i, t_s - starts_[i]).value;
    const double w = air * (settings_.wind_speed_mps + settings_.wind_shear_mps_per_km *
                                                           std::max(0.0, s.height_m - settings_.field_elevation_m) / 1e3);
    s.wind_north_mps = w * wind_n_;
    s.wind_east_mps = w * wind_e_;
    s.magnetic_variation_rad = settings_.magnetic_variation_deg * kDeg;
    s.terrain_height_m = terrain_height_m(s.lat_rad, s.lon_rad);

    const double oh = settings_.other_heading_deg * kDeg;
    const double on = settings_.other_start_north_m + settings_.other_speed_mps * std::cos(oh) * t_s;
    const double oe = settings_.other_start_east_m + settings_.other_speed_mps * std::sin(oh) * t_s;
    s.other_lat_rad = origin_.lat_rad + on / north_scale_;
    s.other_lon_rad = origin_.lon_rad + oe / east_scale_;
    s.other_height_m = settings_.other_height_m;
    s.other_v_north_mps = settings_.other_speed_mps * std::cos(oh);
    s.other_v_east_mps = settings_.other_speed_mps * std::sin(oh);
    complete_truth(s, {settings_.qnh_pa, settings_.isa_deviation_k});
    return s;
}

}  // namespace hilgate::models
