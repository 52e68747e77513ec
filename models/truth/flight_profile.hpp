#pragma once
// A flight-profile generator: segments (taxi, take-off roll, climb, level turn, cruise, descent, approach)
// that command speed, vertical speed and turn rate, blended smoothly (quintic, so accelerations are
// continuous). Heading and height are integrated analytically; position is integrated on 1 s nodes (Simpson)
// and between them. Also generates the terrain under the aircraft and a second aircraft on a straight track.
#include <string_view>
#include <vector>

#include "models/truth/truth_state.hpp"
#include "models/truth/wgs84.hpp"

namespace hilgate::models {

enum class SegmentKind { taxi, takeoff_roll, climb, level_turn, cruise, descent, approach };
std::string_view to_string(SegmentKind kind);
bool parse_segment_kind(std::string_view text, SegmentKind& kind);

struct Segment {
    SegmentKind kind = SegmentKind::cruise;
    double duration_s = 60.0;
    double speed_mps = 100.0;  // ground speed on the ground (taxi, take-off roll), true airspeed in the air
    double vertical_speed_mps = 0.0;
    double turn_rate_degps = 0.0;  // positive to the right
    double transition_s = 10.0;    // blend time from the previous segment's values
};

// A level turn of heading_change_deg (positive right) at a bank angle: duration = change / rate,
// rate = g tan(bank) / V (coordinated turn). The change is exact when the next segment's transition_s equals
// this one's (the roll-in inside the turn balances the roll-out inside the next segment).
Segment level_turn(double heading_change_deg, double bank_deg, double speed_mps, double transition_s = 8.0);

struct ProfileSettings {
    double start_lat_deg = 50.4017;  // Kyiv-Zhuliany
    double start_lon_deg = 30.4497;
    double field_elevation_m = 179.0;
    double start_heading_deg = 262.0;
    double start_utc_s = 1782900000.0;  // 2026-07-01 ~10:00 UTC
    double wind_from_deg = 300.0;
    double wind_speed_mps = 8.0;
    double wind_shear_mps_per_km = 2.0;  // extra wind speed per km above the field
    double qnh_pa = 101325.0;
    double isa_deviation_k = 0.0;
    double magnetic_variation_deg = 8.0;
    double terrain_amplitude_m = 60.0;  // hills fade in from 2 km to 6 km from the start
    double terrain_wavelength_m = 9000.0;
    double reference_aoa_deg = 3.0;  // angle of attack at the reference speed; scales with 1/V^2
    double reference_aoa_speed_mps = 150.0;
    // Second aircraft: straight, level, constant speed, starting at an offset from the start point.
    double other_start_north_m = 20000.0;
    double other_start_east_m = -15000.0;
    double other_height_m = 2500.0;
    double other_speed_mps = 140.0;
    double other_heading_deg = 120.0;
};

class FlightProfile final : public TruthSource {
  public:
    FlightProfile(ProfileSettings settings, std::vector<Segment> segments);
    // The built-in demo: taxi, take-off, climb, two turns, cruise, descent, approach (~10.5 min airborne).
    static FlightProfile demo();
    static std::vector<Segment> demo_segments();

    TruthState at(double t_s) override;
    double duration_s() const override { return duration_s_; }
    const ProfileSettings& settings() const { return settings_; }
    const std::vector<Segment>& segments() const { return segments_; }
    double terrain_height_m(double lat_rad, double lon_rad) const;

  private:
    struct Channel {  // one commanded quantity blended across segments
        std::vector<double> start_value;
        std::vector<double> target;
        std::vector<double> integral_at_start;
    };
    struct Command {
        double value, rate, integral;
    };
    struct Node {
        double lat_rad, lon_rad, v_n, v_e, h;
        double north_radius, east_radius;  // metres per radian of latitude / longitude at the node
    };
    static Node with_radii(Node n);
    struct Kinematics {  // every commanded quantity at one time, with its rate
        double v, v_dot, psi, psi_dot, psi_ddot, vs, vs_dot, air, air_dot, h;
        double cos_psi, sin_psi;  // both the position integration and the motion need them
    };
    Command command(const Channel& c, std::size_t segment, double tau) const;
    std::size_t segment_at(double t_s);
    // The memo remembers sin/cos of the heading: unchanged outside turns.
    Kinematics kinematics(double t_s, SinCosMemo& psi);
    void ground_velocity(const Kinematics& k, double& v_n, double& v_e) const;
    Node advance(const Node& from, double t0, double t1, const Kinematics& end);
    void fill_motion(const Kinematics& k, TruthState& s);
    void build_channel(Channel& c, double initial, double (*pick)(const Segment&));

    ProfileSettings settings_;
    std::vector<Segment> segments_;
    std::vector<double> starts_;
    std::vector<double> transitions_;
    Channel speed_, vertical_, turn_, airborne_;
    double duration_s_ = 0.0;
    double wind_n_ = 0.0, wind_e_ = 0.0, other_v_n_ = 0.0, other_v_e_ = 0.0;
    wgs84::Geodetic origin_;
    double north_scale_ = 1.0, east_scale_ = 1.0;  // metres per radian at the start point
    std::vector<Node> nodes_;                      // at integer seconds
    TruthMemo memo_;          // its heading memo also serves the heading at the state's own time
    SinCosMemo mid_heading_;  // the heading at Simpson midpoints
    std::size_t segment_hint_ = 0;
    Memo2<atan2_rad> flight_path_angle_;
    Memo<atan_rad> bank_angle_;
};

}  // namespace hilgate::models
