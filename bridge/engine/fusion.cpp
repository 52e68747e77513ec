#include "bridge/engine/fusion.hpp"

#include <algorithm>
#include <cmath>

#include "models/truth/wgs84.hpp"

namespace hilgate::engine {

using config::kBaro, config::kRadio, config::kInsLatitude, config::kInsLongitude, config::kGnssLatitude,
    config::kGnssLongitude;

void Track::add(double t_s, double value, double quantum) {
    t_[0] = t_[1], v_[0] = v_[1];
    t_[1] = t_s, v_[1] = value;
    quantum_ = quantum;
    n_ = std::min(n_ + 1, 2);
}

double Track::at(double t_s) const {
    const double span = t_[1] - t_[0];
    if (n_ < 2 || span <= 0) return v_[1];
    // Extrapolated by one sample interval at most: beyond it the last value is as good a guess.
    const double t = std::clamp(t_s, t_[0], t_[1] + span);
    return v_[0] + (v_[1] - v_[0]) * (t - t_[0]) / span;
}

void AltitudeFusion::observe(std::size_t role, double t_s, double value, double quantum, const models::TruthState& truth) {
    tracks_[role].add(t_s, value, quantum);
    if (role != kBaro) return;  // the blend steps with the baro samples, using the radio height at that time
    std::optional<double> radio;
    if (tracks_[kRadio].fresh(t_s, max_age_s_)) radio = tracks_[kRadio].at(t_s);
    const double dt = last_update_s_ < 0 ? 0.0 : t_s - last_update_s_;
    calibrated_ |= blender_.update(dt, value, radio, truth.terrain_height_m).radio_used;
    last_update_s_ = t_s;
}

std::optional<double> AltitudeFusion::substitute(std::size_t role, double t_s, const models::TruthState& truth) const {
    if (!calibrated_) return std::nullopt;
    const double bias = blender_.estimate().baro_error_m;  // frozen while the baro is not fed (FAILED)
    if (role == kBaro) {
        if (!tracks_[kRadio].fresh(t_s, max_age_s_)) return std::nullopt;
        const double radio = tracks_[kRadio].at(t_s);
        if (radio > max_height_m_) return std::nullopt;
        return radio + truth.terrain_height_m + bias;
    }
    if (!tracks_[kBaro].fresh(t_s, max_age_s_)) return std::nullopt;
    const double height = tracks_[kBaro].at(t_s) - bias - truth.terrain_height_m;
    if (height < 0 || height > max_height_m_) return std::nullopt;  // the blend only stands in at low level
    return height;
}

void InsGnssFusion::step(double t_s, const models::TruthState& truth) {
    // The accelerations drive only the azimuth error's coupling: the truth's stand in for the INS's own.
    if (last_step_s_ >= 0 && t_s > last_step_s_)
        filter_.propagate(t_s - last_step_s_, truth.a_north_mps2, truth.a_east_mps2, truth.lat_rad, truth.height_m);
    last_step_s_ = t_s;
}

void InsGnssFusion::observe(std::size_t role, double t_s, double value, double quantum, const models::TruthState&) {
    tracks_[role].add(t_s, value, quantum);
    if (role == kGnssLatitude || role == kGnssLongitude) update(t_s);
}

void InsGnssFusion::update(double t_s) {
    double t_u = t_s;  // the latest time all four positions are known at
    for (const auto& track : tracks_) {
        if (!track.fresh(t_s, max_age_s_)) return;
        t_u = std::min(t_u, track.last_t());
    }
    if (t_u - last_update_s_ < interval_s_) return;
    const models::NavSolution ins{tracks_[kInsLatitude].at(t_u), tracks_[kInsLongitude].at(t_u), 0, 0, 0};
    const models::NavSolution gnss{tracks_[kGnssLatitude].at(t_u), tracks_[kGnssLongitude].at(t_u), 0, 0, 0};
    // Both words' resolutions add their quantisation noise (q^2/12) to the fix's own sigma, in metres.
    const double lat = gnss.lat_deg * models::wgs84::kDeg;
    const double north_m_per_deg = models::wgs84::meridian_radius_m(lat) * models::wgs84::kDeg;
    const double east_m_per_deg = models::wgs84::prime_vertical_radius_m(lat) * std::cos(lat) * models::wgs84::kDeg;
    const auto sigma = [&](std::size_t a, std::size_t b, double m_per_deg) {
        const double qa = tracks_[a].quantum() * m_per_deg, qb = tracks_[b].quantum() * m_per_deg;
        return std::sqrt(settings_.gnss_position_sigma_m * settings_.gnss_position_sigma_m + (qa * qa + qb * qb) / 12.0);
    };
    // Velocities are not bound: a sigma of 1 km/s makes their (zero) innovation carry no weight.
    constexpr double kUnmeasuredMps = 1e3;
    filter_.update(ins, gnss,
                   {sigma(kInsLatitude, kGnssLatitude, north_m_per_deg), sigma(kInsLongitude, kGnssLongitude, east_m_per_deg),
                    kUnmeasuredMps, kUnmeasuredMps});
    ++updates_;
    last_update_s_ = t_u;
}

std::optional<double> InsGnssFusion::substitute(std::size_t role, double t_s, const models::TruthState&) const {
    constexpr std::uint64_t kConverged = 5;  // fixes before the error estimate stands in for a sensor
    if (updates_ < kConverged) return std::nullopt;
    if (role == kGnssLatitude || role == kGnssLongitude) {
        if (!tracks_[kInsLatitude].fresh(t_s, max_age_s_) || !tracks_[kInsLongitude].fresh(t_s, max_age_s_))
            return std::nullopt;
        const auto c = filter_.corrected({tracks_[kInsLatitude].at(t_s), tracks_[kInsLongitude].at(t_s), 0, 0, 0});
        return role == kGnssLatitude ? c.lat_deg : c.lon_deg;
    }
    const std::size_t gnss = role == kInsLatitude ? kGnssLatitude : kGnssLongitude;
    if (!tracks_[gnss].fresh(t_s, max_age_s_)) return std::nullopt;
    return tracks_[gnss].at(t_s);
}

Fusions::Fusions(const std::vector<config::FusionConfig>& configs, std::size_t parameters) : roles_(parameters) {
    fusions_.reserve(configs.size());
    for (const auto& c : configs) {
        if (c.kind == config::FusionKind::altitude) fusions_.emplace_back(std::in_place_type<AltitudeFusion>, c);
        else fusions_.emplace_back(std::in_place_type<InsGnssFusion>, c);
        for (std::size_t r = 0; r < c.inputs.size(); ++r) roles_[c.inputs[r]] = {fusions_.size() - 1, r};
    }
}

void Fusions::observe(std::size_t parameter, double t_s, double value, double quantum, const models::TruthState& truth) {
    const Role& r = roles_[parameter];
    if (r.fusion == kNone) return;
    std::visit([&](auto& f) { f.observe(r.role, t_s, value, quantum, truth); }, fusions_[r.fusion]);
}

void Fusions::step(double t_s, const models::TruthState& truth) {
    for (auto& fusion : fusions_) std::visit([&](auto& f) { f.step(t_s, truth); }, fusion);
}

std::optional<double> Fusions::substitute(std::size_t parameter, double t_s, const models::TruthState& truth) const {
    const Role& r = roles_[parameter];
    if (r.fusion == kNone) return std::nullopt;
    return std::visit([&](const auto& f) { return f.substitute(r.role, t_s, truth); }, fusions_[r.fusion]);
}

}  // namespace hilgate::engine
