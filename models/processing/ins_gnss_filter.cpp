#include "models/processing/ins_gnss_filter.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "models/truth/wgs84.hpp"

namespace hilgate::models {
namespace {
enum { kPn, kPe, kVn, kVe, kTn, kTe, kPsi };
constexpr double kRad2Deg = 180.0 / wgs84::kPi;
}  // namespace

InsGnssFilter::InsGnssFilter(InsGnssFilterSettings settings) : s_(settings) {
    p_.diagonal() << s_.initial_position_sigma_m * s_.initial_position_sigma_m,
        s_.initial_position_sigma_m * s_.initial_position_sigma_m,
        s_.initial_velocity_sigma_mps * s_.initial_velocity_sigma_mps,
        s_.initial_velocity_sigma_mps * s_.initial_velocity_sigma_mps,
        s_.initial_tilt_sigma_rad * s_.initial_tilt_sigma_rad,
        s_.initial_tilt_sigma_rad * s_.initial_tilt_sigma_rad,
        s_.initial_azimuth_sigma_rad * s_.initial_azimuth_sigma_rad;
}

void InsGnssFilter::propagate(double dt_s, double an, double ae, double lat_rad, double height_m) {
    pending_s_ += dt_s;
    sum_an_ += an * dt_s;
    sum_ae_ += ae * dt_s;
    lat_rad_ = lat_rad;
    height_m_ = height_m;
    if (pending_s_ >= s_.max_propagation_s) flush();
}

void InsGnssFilter::flush() {
    const double dt = pending_s_;
    if (dt <= 0.0) return;
    const double an = sum_an_ / dt, ae = sum_ae_ / dt;
    const double r =
        std::sqrt(wgs84::meridian_radius_m(lat_rad_) * wgs84::prime_vertical_radius_m(lat_rad_)) + height_m_;
    const double g = wgs84::normal_gravity_mps2(lat_rad_, height_m_);
    // exp(F dt) in closed form: per channel the Schuler transition of (p, v, tilt); the azimuth error acts as
    // a constant acceleration a_cross * psi over the interval.
    const double nu = std::sqrt(g / r), c = std::cos(nu * dt), s = std::sin(nu * dt);
    Matrix phi = Matrix::Identity();
    const int channels[2][3] = {{kPn, kVn, kTn}, {kPe, kVe, kTe}};
    const double cross[2] = {ae, -an};
    for (int ch = 0; ch < 2; ++ch) {
        const int p = channels[ch][0], v = channels[ch][1], t = channels[ch][2];
        phi(p, v) = s / nu;
        phi(p, t) = -g * (1 - c) / (nu * nu);
        phi(v, v) = c;
        phi(v, t) = -g * s / nu;
        phi(t, v) = nu * s / g;
        phi(t, t) = c;
        phi(p, kPsi) = cross[ch] * (1 - c) / (nu * nu);
        phi(v, kPsi) = cross[ch] * s / nu;
        phi(t, kPsi) = cross[ch] * (1 - c) / g;
    }
    Matrix q = Matrix::Zero();
    q(kVn, kVn) = q(kVe, kVe) = s_.accel_noise_mps2 * s_.accel_noise_mps2;
    q(kTn, kTn) = q(kTe, kTe) = s_.gyro_noise_radps * s_.gyro_noise_radps;
    q(kPsi, kPsi) = s_.azimuth_noise_radps * s_.azimuth_noise_radps;
    x_ = phi * x_;
    p_ = phi * p_ * phi.transpose() + 0.5 * (phi * q * phi.transpose() + q) * dt;
    pending_s_ = sum_an_ = sum_ae_ = 0.0;
}

double InsGnssFilter::update(const NavSolution& ins, const NavSolution& gnss) {
    return update(ins, gnss,
                  {s_.gnss_position_sigma_m, s_.gnss_position_sigma_m, s_.gnss_velocity_sigma_mps,
                   s_.gnss_velocity_sigma_mps});
}

double InsGnssFilter::update(const NavSolution& ins, const NavSolution& gnss, const GnssSigma& sigma) {
    flush();
    const double lat = gnss.lat_deg * wgs84::kDeg;
    const double m = wgs84::meridian_radius_m(lat) + height_m_;
    const double n = (wgs84::prime_vertical_radius_m(lat) + height_m_) * std::cos(lat);
    Eigen::Vector4d z((ins.lat_deg - gnss.lat_deg) * wgs84::kDeg * m,
                      wgs84::wrap_pi((ins.lon_deg - gnss.lon_deg) * wgs84::kDeg) * n,
                      ins.v_north_mps - gnss.v_north_mps, ins.v_east_mps - gnss.v_east_mps);
    Eigen::Matrix<double, 4, kStates> h = Eigen::Matrix<double, 4, kStates>::Zero();
    h(0, kPn) = h(1, kPe) = h(2, kVn) = h(3, kVe) = 1.0;
    Eigen::Matrix4d rm = Eigen::Matrix4d::Zero();
    rm(0, 0) = sigma.north_m * sigma.north_m;
    rm(1, 1) = sigma.east_m * sigma.east_m;
    rm(2, 2) = sigma.v_north_mps * sigma.v_north_mps;
    rm(3, 3) = sigma.v_east_mps * sigma.v_east_mps;
    const Eigen::Vector4d innovation = z - h * x_;
    const Eigen::Matrix4d s = h * p_ * h.transpose() + rm;
    const Eigen::LDLT<Eigen::Matrix4d> ldlt(s);
    const Eigen::Matrix<double, kStates, 4> k = (ldlt.solve(h * p_)).transpose();
    x_ += k * innovation;
    // Joseph form keeps P symmetric and positive.
    const Matrix ikh = Matrix::Identity() - k * h;
    p_ = ikh * p_ * ikh.transpose() + k * rm * k.transpose();
    lat_rad_ = lat;
    return innovation.dot(ldlt.solve(innovation));
}

NavSolution InsGnssFilter::corrected(const NavSolution& ins) const {
    const double lat = ins.lat_deg * wgs84::kDeg;
    const double m = wgs84::meridian_radius_m(lat) + height_m_;
    const double n = (wgs84::prime_vertical_radius_m(lat) + height_m_) * std::cos(lat);
    NavSolution out = ins;
    out.lat_deg -= x_[kPn] / m * kRad2Deg;
    out.lon_deg -= x_[kPe] / n * kRad2Deg;
    out.v_north_mps -= x_[kVn];
    out.v_east_mps -= x_[kVe];
    out.heading_deg = wgs84::wrap_360(ins.heading_deg - x_[kPsi] * kRad2Deg);
    return out;
}

InsErrorEstimate InsGnssFilter::estimate() const {
    InsErrorEstimate e;
    e.north_m = x_[kPn];
    e.east_m = x_[kPe];
    e.v_north_mps = x_[kVn];
    e.v_east_mps = x_[kVe];
    e.tilt_north_rad = x_[kTn];
    e.tilt_east_rad = x_[kTe];
    e.azimuth_rad = x_[kPsi];
    e.sigma_north_m = std::sqrt(p_(kPn, kPn));
    e.sigma_east_m = std::sqrt(p_(kPe, kPe));
    e.sigma_v_north_mps = std::sqrt(p_(kVn, kVn));
    e.sigma_v_east_mps = std::sqrt(p_(kVe, kVe));
    e.sigma_azimuth_rad = std::sqrt(p_(kPsi, kPsi));
    return e;
}

}  // namespace hilgate::models
