#pragma once
// Validation of one parameter against its reference: residual, normalised test ratio r^2 / (k^2 sigma^2) (the
// PX4 EKF2 / ArduPilot EKF3 innovation test), a low-passed ratio, and a debounced health state machine
// OK -> SUSPECT -> FAILED with recovery. Pure: time comes in with every call.
#include <cstdint>
#include <optional>
#include <string>

namespace hilgate::validate {

enum class Health : std::uint8_t { ok, suspect, failed };
std::string_view to_string(Health h);

// Why a parameter is not OK; several can hold at once.
enum Reason : std::uint16_t {
    kResidual = 1 << 0,  // test ratio above 1
    kStatus = 1 << 1,    // the bus said the data are not valid (SSM NCD / test / failure, CANaerospace error)
    kFailure = 1 << 2,   // the sensor declared itself failed (SSM failure warning): FAILED at once
    kParity = 1 << 3,    // parity / CRC / framing error on the word that carried it
    kStale = 1 << 4,     // no sample within the staleness limit
    kFrozen = 1 << 5,    // the same raw value too many times in a row
    kNoReference = 1 << 6,
    kStimulus = 1 << 7,  // validation paused: the stimulus feeding it is not at its set-point, or failed
};
std::string reasons_text(std::uint16_t reasons);  // "residual+stale", "" for none

struct ValidationSettings {
    double gate_sigma = 5.0;       // k: a sample is rejected when |r| > k sigma
    double ratio_tau_s = 1.0;      // low-pass time constant of the filtered ratio
    double confirm_s = 0.5;        // SUSPECT becomes FAILED after this long rejected
    double recover_s = 3.0;        // FAILED becomes OK after this long accepted
    double stale_factor = 2.0;     // stale when the age exceeds stale_factor * max interval
    int frozen_samples = 0;        // identical raw values in a row that count as frozen (0: off)
};

struct Observation {
    double t_s = 0;
    double measured = 0;
    double expected = 0;
    double sigma = 0;  // of measured - expected, all error terms and the quantisation included
    bool status_valid = true;
    bool failure_declared = false;
    bool parity_ok = true;
    std::uint32_t raw = 0;  // the raw bus value, for the frozen check
};

struct Transition {
    double t_s;
    Health from;
    Health to;
    std::uint16_t reasons;
};

struct ValidatorCounters {
    std::uint64_t samples = 0;
    std::uint64_t rejected = 0;
    std::uint64_t status_invalid = 0;
    std::uint64_t parity_errors = 0;
    std::uint64_t too_fast = 0;
    std::uint64_t stale_events = 0;
    std::uint64_t transitions = 0;
    std::uint64_t paused = 0;  // samples not judged while the stimulus was unsettled
};

class Validator {
public:
    // Intervals in seconds; 0 disables the rate / staleness checks. `latency_allowance_s` widens the staleness
    // limit for transport latency (a pty's flush runs in a kernel worker; it is magnified by simulation speed).
    Validator(ValidationSettings settings, double min_interval_s, double max_interval_s,
              double latency_allowance_s = 0);

    std::optional<Transition> observe(const Observation& o);
    // A sample heard while its stimulus is not settled: it keeps the stream fresh but is not judged, and the
    // health stands where it is (reason stimulus until the next judged sample).
    void pause(double t_s);
    // Between samples: staleness. `t_s` is the current time.
    std::optional<Transition> tick(double t_s);

    Health health() const { return health_; }
    std::uint16_t reasons() const { return reasons_; }
    double residual() const { return residual_; }
    double ratio() const { return ratio_; }
    double filtered_ratio() const { return filtered_; }
    double last_sample_s() const { return last_t_; }
    bool has_sample() const { return has_sample_; }
    const ValidatorCounters& counters() const { return counters_; }
    const ValidationSettings& settings() const { return settings_; }

private:
    std::optional<Transition> move_to(Health next, double t_s);

    ValidationSettings settings_;
    double min_interval_s_;
    double stale_after_s_;
    Health health_ = Health::ok;
    std::uint16_t reasons_ = 0;
    double residual_ = 0, ratio_ = 0, filtered_ = 0;
    double last_t_ = 0, start_t_ = -1, suspect_since_ = 0, last_rejected_ = -1e300;
    bool has_sample_ = false, stale_ = false;
    std::uint32_t last_raw_ = 0;
    int same_raw_ = 0;
    ValidatorCounters counters_;
};

// Online bias estimation while healthy, and the corrected value: measured - bias.
struct CorrectionSettings {
    bool remove_bias = true;
    double bias_tau_s = 30.0;       // low-pass of the residual
    double bias_max_ratio = 0.25;   // only samples this consistent with the reference teach the bias
};

class BiasEstimator {
public:
    explicit BiasEstimator(CorrectionSettings s) : settings_(s) {}
    void learn(double residual, double ratio, Health health, double dt_s);
    double corrected(double measured) const { return settings_.remove_bias ? measured - bias_ : measured; }
    double bias() const { return bias_; }

private:
    CorrectionSettings settings_;
    double bias_ = 0;
    std::uint64_t learned_ = 0;
};

}  // namespace hilgate::validate
