#include "models/sensors/gnss.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace hilgate::models::gnss {
namespace {
using wgs84::kPi;

}  // namespace

std::string_view to_string(SolveError e) {
    switch (e) {
        case SolveError::too_few_satellites:
            return "fewer than 4 satellites";
        case SolveError::too_many_satellites:
            return "more than 64 satellites";
        case SolveError::singular_geometry:
            return "singular satellite geometry";
        case SolveError::no_convergence:
            return "the iteration did not converge";
    }
    return "?";
}

std::size_t WalkerConstellation::at(double t_s, std::span<SatelliteState> out) const {
    const double a = orbit_radius_m;
    const double n = std::sqrt(wgs84::kGM_m3ps2 / (a * a * a));
    const double inc = inclination_deg * wgs84::kDeg;
    const double ci = std::cos(inc), si = std::sin(inc);
    const int per_plane = satellites / planes;
    const std::size_t count = std::min(out.size(), static_cast<std::size_t>(satellites));
    for (std::size_t k = 0; k < count; ++k) {
        const int plane = static_cast<int>(k) / per_plane;
        const int slot = static_cast<int>(k) % per_plane;
        const double raan = 2.0 * kPi * plane / planes - wgs84::kEarthRate_radps * t_s;
        const double u = 2.0 * kPi * slot / per_plane + 2.0 * kPi * phasing * plane / satellites + n * t_s;
        const double cu = std::cos(u), su = std::sin(u), co = std::cos(raan), so = std::sin(raan);
        const double xp = a * cu, yp = a * su;
        SatelliteState& s = out[k];
        s.id = static_cast<int>(k) + 1;
        s.position_m = {xp * co - yp * ci * so, xp * so + yp * ci * co, yp * si};
        const double dxu = -a * su * co - a * cu * ci * so;
        const double dyu = -a * su * so + a * cu * ci * co;
        const double dzu = a * cu * si;
        s.velocity_mps = {n * dxu + wgs84::kEarthRate_radps * s.position_m[1],
                          n * dyu - wgs84::kEarthRate_radps * s.position_m[0], n * dzu};
    }
    return count;
}

double elevation_rad(const Vec3& rx, const Vec3& sat) {
    const auto g = wgs84::geodetic_from_ecef(rx);
    const auto ned = wgs84::ned_from_ecef_delta(g, {sat[0] - rx[0], sat[1] - rx[1], sat[2] - rx[2]});
    return std::atan2(-ned[2], std::hypot(ned[0], ned[1]));
}

namespace {
// Satellite position and velocity as used in the equations, with the optional Earth-rotation correction.
void satellite(const Observation& o, const Eigen::Vector4d& x, const SolveOptions& opt, Eigen::Vector3d& r,
               Eigen::Vector3d& v) {
    r = Eigen::Vector3d(o.position_m[0], o.position_m[1], o.position_m[2]);
    v = Eigen::Vector3d(o.velocity_mps[0], o.velocity_mps[1], o.velocity_mps[2]);
    if (!opt.earth_rotation) return;
    const double theta = wgs84::kEarthRate_radps * (r - x.head<3>()).norm() / wgs84::kSpeedOfLight_mps;
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(-theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    r = rot * r;
    v = rot * v;
}

Eigen::Vector4d design_row(const Eigen::Vector3d& los) {
    return {-los[0], -los[1], -los[2], 1.0};
}

// The linearisation at the estimate x: line-of-sight unit vectors, the normal matrix H^T H, the pseudorange
// residuals r (measured - computed) and H^T r.
void linearise(std::span<const Observation> obs, const Eigen::Vector4d& x, const SolveOptions& options,
               std::array<Eigen::Vector3d, kMaxSatellites>& los, Eigen::Matrix4d& normal,
               std::array<double, kMaxSatellites>& residual, Eigen::Vector4d& rhs) {
    normal.setZero();
    rhs.setZero();
    for (std::size_t i = 0; i < obs.size(); ++i) {
        Eigen::Vector3d rs, vs;
        satellite(obs[i], x, options, rs, vs);
        const Eigen::Vector3d d = rs - x.head<3>();
        const double range = d.norm();
        los[i] = d / range;
        const Eigen::Vector4d h = design_row(los[i]);
        normal.noalias() += h * h.transpose();
        residual[i] = obs[i].pseudorange_m - range - x[3];
        rhs.noalias() += h * residual[i];
    }
}
}  // namespace

std::optional<Solution> solve(std::span<const Observation> obs, SolveError* error, const Vec3& initial,
                              SolveOptions options) {
    auto fail = [&](SolveError e) -> std::optional<Solution> {
        if (error) *error = e;
        return std::nullopt;
    };
    const std::size_t m = obs.size();
    if (m < 4) return fail(SolveError::too_few_satellites);
    if (m > kMaxSatellites) return fail(SolveError::too_many_satellites);
    Solution sol;
    sol.count = m;
    Eigen::Vector4d x(initial[0], initial[1], initial[2], 0.0);
    Eigen::Matrix4d normal;
    std::array<Eigen::Vector3d, kMaxSatellites> los;
    std::array<double, kMaxSatellites> residual;
    Eigen::Vector4d rhs;
    bool converged = false;
    for (int it = 1; it <= 30 && !converged; ++it) {
        linearise(obs, x, options, los, normal, residual, rhs);
        const Eigen::LDLT<Eigen::Matrix4d> ldlt(normal);
        if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12))
            return fail(SolveError::singular_geometry);
        const Eigen::Vector4d dx = ldlt.solve(rhs);
        x += dx;
        sol.iterations = it;
        converged = dx.head<3>().norm() < 1e-7 && std::abs(dx[3]) < 1e-7;
    }
    if (!converged) return fail(SolveError::no_convergence);
    // Geometry and residuals at the solution.
    linearise(obs, x, options, los, normal, sol.residuals_m, rhs);
    const Eigen::Matrix4d g = normal.inverse();
    if (!g.allFinite() || g.diagonal().minCoeff() <= 0.0) return fail(SolveError::singular_geometry);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) sol.cofactor[static_cast<std::size_t>(r * 4 + c)] = g(r, c);
    sol.position_m = {x[0], x[1], x[2]};
    sol.clock_bias_m = x[3];
    const auto geo = wgs84::geodetic_from_ecef(sol.position_m);
    const auto rot = wgs84::ecef_to_ned_rotation(geo.lat_rad, geo.lon_rad);
    const Eigen::Matrix3d rm = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(rot.data());
    const Eigen::Matrix3d gn = rm * g.topLeftCorner<3, 3>() * rm.transpose();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) sol.cofactor_ned[static_cast<std::size_t>(r * 3 + c)] = gn(r, c);
    sol.gdop = std::sqrt(g.trace());
    sol.pdop = std::sqrt(g(0, 0) + g(1, 1) + g(2, 2));
    sol.tdop = std::sqrt(g(3, 3));
    sol.hdop = std::sqrt(gn(0, 0) + gn(1, 1));
    sol.vdop = std::sqrt(gn(2, 2));

    bool rates = true;
    for (const auto& o : obs) rates = rates && o.has_rate;
    if (rates) {
        // D_i' - e_i.v_i = -e_i.v + dD': linear in (v, dD').
        Eigen::Vector4d b = Eigen::Vector4d::Zero();
        for (std::size_t i = 0; i < m; ++i) {
            Eigen::Vector3d rs, vs;
            satellite(obs[i], x, options, rs, vs);
            b += design_row(los[i]) * (obs[i].pseudorange_rate_mps - los[i].dot(vs));
        }
        const Eigen::Vector4d v = g * b;
        sol.has_velocity = true;
        sol.velocity_mps = {v[0], v[1], v[2]};
        sol.clock_drift_mps = v[3];
    }
    return sol;
}

}  // namespace hilgate::models::gnss
