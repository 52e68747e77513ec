#pragma once
// Integrated processing (seed 3.1 + 3.9): an INS + GNSS error-state Kalman filter. States: north/east
// position error, north/east velocity error, platform tilts, azimuth error, with the Schuler dynamics of the
// full INS model. The covariance is propagated in one exact step (matrix exponential) per measurement or per
// max_propagation_s, so the filter costs almost nothing at the INS rate.
#include <Eigen/Core>

namespace hilgate::models {

struct InsGnssFilterSettings {
    double gnss_position_sigma_m = 4.0;
    double gnss_velocity_sigma_mps = 0.1;
    double accel_noise_mps2 = 2e-3;     // white acceleration error density, m/s^2 per sqrt(Hz)
    double gyro_noise_radps = 1e-6;     // white tilt-rate density, rad/s per sqrt(Hz)
    double azimuth_noise_radps = 2e-6;  // azimuth error random walk, rad/s per sqrt(Hz)
    double initial_position_sigma_m = 50.0;
    double initial_velocity_sigma_mps = 0.5;
    double initial_tilt_sigma_rad = 2e-4;
    double initial_azimuth_sigma_rad = 2e-3;
    double max_propagation_s = 1.0;
};

// A navigation solution as the filter sees it (INS output, GNSS output or the corrected one).
struct NavSolution {
    double lat_deg = 0.0;
    double lon_deg = 0.0;
    double v_north_mps = 0.0;
    double v_east_mps = 0.0;
    double heading_deg = 0.0;
};

struct InsErrorEstimate {
    double north_m = 0.0, east_m = 0.0;
    double v_north_mps = 0.0, v_east_mps = 0.0;
    double tilt_north_rad = 0.0, tilt_east_rad = 0.0;
    double azimuth_rad = 0.0;
    double sigma_north_m = 0.0, sigma_east_m = 0.0, sigma_v_north_mps = 0.0, sigma_v_east_mps = 0.0;
    double sigma_azimuth_rad = 0.0;
};

class InsGnssFilter {
  public:
    static constexpr int kStates = 7;
    using Vector = Eigen::Matrix<double, kStates, 1>;
    using Matrix = Eigen::Matrix<double, kStates, kStates>;

    explicit InsGnssFilter(InsGnssFilterSettings settings = {});
    // Advances time with the current (INS-measured) north/east accelerations; cheap: accumulates.
    void propagate(double dt_s, double accel_north_mps2, double accel_east_mps2, double lat_rad,
                   double height_m);
    // Measurement update with simultaneous INS and GNSS solutions (z = INS - GNSS). Returns the normalised
    // innovation squared (chi-square with 4 degrees of freedom when the filter is consistent).
    double update(const NavSolution& ins, const NavSolution& gnss);
    // The same with the GNSS fix's own standard deviations (e.g. the gnss model's reference sigmas).
    struct GnssSigma {
        double north_m, east_m, v_north_mps, v_east_mps;
    };
    double update(const NavSolution& ins, const NavSolution& gnss, const GnssSigma& sigma);
    // The INS solution minus the estimated INS errors.
    NavSolution corrected(const NavSolution& ins) const;
    InsErrorEstimate estimate() const;
    const Vector& state() const { return x_; }
    const Matrix& covariance() const { return p_; }

  private:
    void flush();
    InsGnssFilterSettings s_;
    Vector x_ = Vector::Zero();
    Matrix p_ = Matrix::Zero();
    double pending_s_ = 0.0, sum_an_ = 0.0, sum_ae_ = 0.0;
    double lat_rad_ = 0.0, height_m_ = 0.0;
};

}  // namespace hilgate::models
