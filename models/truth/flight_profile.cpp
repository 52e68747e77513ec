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

// Quintic smoothstep S(x) = 10x^3 - 15x^4 + 6x^5, its derivative and its integral from 0.
double s5(double x) {
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}
double s5_rate(double x) {
    return 30.0 * x * x * (1.0 - x) * (1.0 - x);
}
double s5_integral(double x) {
    return x * x * x * x * (2.5 + x * (-3.0 + x));
}

bool on_ground(SegmentKind k) {
    return k == SegmentKind::taxi || k == SegmentKind::takeoff_roll;
}
}  // namespace

std::string_view to_string(SegmentKind kind) {
    switch (kind) {
        case SegmentKind::taxi:
            return "taxi";
        case SegmentKind::takeoff_roll:
            return "takeoff_roll";
        case SegmentKind::climb:
            return "climb";
        case SegmentKind::level_turn:
            return "level_turn";
        case SegmentKind::cruise:
            return "cruise";
        case SegmentKind::descent:
            return "descent";
        case SegmentKind::approach:
            return "approach";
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

FlightProfile FlightProfile::demo() {
    return FlightProfile(ProfileSettings{}, demo_segments());
}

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
    other_v_n_ = settings_.other_speed_mps * std::cos(settings_.other_heading_deg * kDeg);
    other_v_e_ = settings_.other_speed_mps * std::sin(settings_.other_heading_deg * kDeg);
    origin_ = {settings_.start_lat_deg * kDeg, settings_.start_lon_deg * kDeg, settings_.field_elevation_m};
    north_scale_ = wgs84::meridian_radius_m(origin_.lat_rad);
    east_scale_ = wgs84::prime_vertical_radius_m(origin_.lat_rad) * std::cos(origin_.lat_rad);
    Node first{origin_.lat_rad, origin_.lon_rad, 0.0, 0.0, settings_.field_elevation_m, 0.0, 0.0};
    const Kinematics start = kinematics(0.0, mid_heading_);
    ground_velocity(start, first.v_n, first.v_e);
    first.h = start.h;
    // One node per second for the whole flight and ten minutes of hold after it: no allocation on the model
    // tick of a run (past that the vector grows, amortised, ~70 bytes per second of hold).
    nodes_.reserve(static_cast<std::size_t>((duration_s_ + 600.0) / kNodeStep_s) + 2);
    nodes_.push_back(with_radii(first));
}

std::size_t FlightProfile::segment_at(double t_s) {
    // Successive calls fall in the same segment: test the last one before searching.
    const std::size_t h = segment_hint_;
    if (starts_[h] <= t_s && (h + 1 == starts_.size() || t_s < starts_[h + 1])) return h;
    auto it = std::upper_bound(starts_.begin(), starts_.end(), t_s);
    segment_hint_ = it == starts_.begin() ? 0 : static_cast<std::size_t>(it - starts_.begin()) - 1;
    return segment_hint_;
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

FlightProfile::Node FlightProfile::with_radii(Node n) {
    n.north_radius = wgs84::meridian_radius_m(n.lat_rad) + n.h;
    n.east_radius = (wgs84::prime_vertical_radius_m(n.lat_rad) + n.h) * std::cos(n.lat_rad);
    return n;
}

FlightProfile::Kinematics FlightProfile::kinematics(double t_s, SinCosMemo& psi) {
    const std::size_t i = segment_at(t_s);
    const double tau = t_s - starts_[i];
    const auto v = command(speed_, i, tau), vs = command(vertical_, i, tau), turn = command(turn_, i, tau);
    const auto air = command(airborne_, i, tau);
    Kinematics k;
    k.v = v.value;
    k.v_dot = v.rate;
    k.psi = settings_.start_heading_deg * kDeg + turn.integral;
    k.psi_dot = turn.value;
    k.psi_ddot = turn.rate;
    k.vs = vs.value;
    k.vs_dot = vs.rate;
    k.air = air.value;
    k.air_dot = air.rate;
    k.h = settings_.field_elevation_m + vs.integral;
    psi.update(k.psi);
    k.cos_psi = psi.cos();
    k.sin_psi = psi.sin();
    return k;
}

void FlightProfile::ground_velocity(const Kinematics& k, double& v_n, double& v_e) const {
    const double above = std::max(0.0, k.h - settings_.field_elevation_m);
    const double w = k.air * (settings_.wind_speed_mps + settings_.wind_shear_mps_per_km * above / 1e3);
    v_n = k.v * k.cos_psi + w * wind_n_;
    v_e = k.v * k.sin_psi + w * wind_e_;
}

// Simpson's rule on the velocity over [t0, t1] (<= 1 s) from a node whose velocity is known; radii from the
// start of the interval. Returns the node at t1 with its velocity.
FlightProfile::Node FlightProfile::advance(const Node& from, double t0, double t1, const Kinematics& end) {
    double nm, em, n1, e1;
    ground_velocity(kinematics(0.5 * (t0 + t1), mid_heading_), nm, em);
    ground_velocity(end, n1, e1);
    const double dt = t1 - t0;
    const double dn = dt / 6.0 * (from.v_n + 4.0 * nm + n1);
    const double de = dt / 6.0 * (from.v_e + 4.0 * em + e1);
    const Node next{
        from.lat_rad + dn / from.north_radius, from.lon_rad + de / from.east_radius, n1, e1, end.h, 0, 0};
    return next;
}

void FlightProfile::fill_motion(const Kinematics& k, TruthState& s) {
    const double above = std::max(0.0, k.h - settings_.field_elevation_m);
    const double w = k.air * (settings_.wind_speed_mps + settings_.wind_shear_mps_per_km * above / 1e3);
    const double w_dot =
        k.air_dot * (settings_.wind_speed_mps + settings_.wind_shear_mps_per_km * above / 1e3) +
        k.air * settings_.wind_shear_mps_per_km * (above > 0.0 ? k.vs : 0.0) / 1e3;
    const double cp = k.cos_psi, sp = k.sin_psi;
    s.v_north_mps = k.v * cp + w * wind_n_;
    s.v_east_mps = k.v * sp + w * wind_e_;
    s.v_down_mps = -k.vs;
    s.a_north_mps2 = k.v_dot * cp - k.v * k.psi_dot * sp + w_dot * wind_n_;
    s.a_east_mps2 = k.v_dot * sp + k.v * k.psi_dot * cp + w_dot * wind_e_;
    s.a_down_mps2 = -k.vs_dot;
    s.wind_north_mps = w * wind_n_;
    s.wind_east_mps = w * wind_e_;

    // Attitude: pitch = flight-path angle + angle of attack (~1/V^2), roll of a coordinated turn; analytic
    // rates.
    const double v_safe = std::max(k.v, 1.0), v_safe_dot = k.v > 1.0 ? k.v_dot : 0.0;
    const double r = settings_.reference_aoa_speed_mps / v_safe;
    const double aoa_free = settings_.reference_aoa_deg * r * r * kDeg;
    const double aoa = std::min(aoa_free, 12.0 * kDeg);
    const double aoa_dot = aoa_free < 12.0 * kDeg ? -2.0 * aoa * v_safe_dot / v_safe : 0.0;
    const double theta_dot = (v_safe * k.vs_dot - k.vs * v_safe_dot) / (v_safe * v_safe + k.vs * k.vs) +
                             k.air_dot * aoa + k.air * aoa_dot;
    const double x = k.v * k.psi_dot / kG;
    const double x_dot = (k.v_dot * k.psi_dot + k.v * k.psi_ddot) / kG;
    const double bank = bank_angle_(x);
    const double phi_dot = k.air_dot * bank + k.air * x_dot / (1.0 + x * x);
    s.heading_rad = wgs84::wrap_two_pi(k.psi);
    s.pitch_rad = flight_path_angle_(k.vs, v_safe) + k.air * aoa;
    s.roll_rad = k.air * bank;
    s.heading_rate_radps = k.psi_dot;
    s.pitch_angle_rate_radps = theta_dot;
    s.roll_angle_rate_radps = phi_dot;
}

double FlightProfile::terrain_height_m(double lat_rad, double lon_rad) const {
    const double north = (lat_rad - origin_.lat_rad) * north_scale_;
    const double east = (lon_rad - origin_.lon_rad) * east_scale_;
    const double d = std::sqrt(north * north + east * east);
    const double fade = s5(std::clamp((d - 2000.0) / 4000.0, 0.0, 1.0));
    const double k = 2.0 * wgs84::kPi / settings_.terrain_wavelength_m;
    const double hills = 0.6 * std::sin(k * north + 0.3) + 0.4 * std::sin(0.7 * k * east + 1.1);
    return settings_.field_elevation_m + settings_.terrain_amplitude_m * fade * hills;
}

TruthState FlightProfile::at(double t_s) {
    t_s = std::max(0.0, t_s);
    const auto k = static_cast<std::size_t>(std::floor(t_s / kNodeStep_s));
    while (nodes_.size() <= k) {
        const double t1 = static_cast<double>(nodes_.size()) * kNodeStep_s;
        nodes_.push_back(
            with_radii(advance(nodes_.back(), t1 - kNodeStep_s, t1, kinematics(t1, mid_heading_))));
    }
    const double tk = static_cast<double>(k) * kNodeStep_s;
    const Kinematics now = kinematics(t_s, memo_.heading);
    const Node pos = t_s > tk ? advance(nodes_[k], tk, t_s, now) : nodes_[k];

    TruthState s;
    s.t_s = t_s;
    s.utc_s = settings_.start_utc_s + t_s;
    s.lat_rad = pos.lat_rad;
    s.lon_rad = pos.lon_rad;
    s.height_m = now.h;
    fill_motion(now, s);
    s.magnetic_variation_rad = settings_.magnetic_variation_deg * kDeg;
    s.terrain_height_m = terrain_height_m(s.lat_rad, s.lon_rad);

    s.other_v_north_mps = other_v_n_;
    s.other_v_east_mps = other_v_e_;
    s.other_lat_rad = origin_.lat_rad + (settings_.other_start_north_m + other_v_n_ * t_s) / north_scale_;
    s.other_lon_rad = origin_.lon_rad + (settings_.other_start_east_m + other_v_e_ * t_s) / east_scale_;
    s.other_height_m = settings_.other_height_m;
    complete_truth(s, {settings_.qnh_pa, settings_.isa_deviation_k}, memo_);
    return s;
}

}  // namespace hilgate::models
