#pragma once
// One scalar measurement channel of the seed's form: output = link(truth + constant + slowly varying error +
// fluctuation), or the discrete pulse form y(k) = x(k) + constant + fluctuation(k) held between pulses.
// noise_sigma is the standard deviation of the fluctuation AT THE OUTPUT: the input noise is scaled by the
// link's exact stationary gain, so sigma means the same at any step size.
#include "models/errors/links.hpp"
#include "models/errors/processes.hpp"
#include "models/errors/rng.hpp"
#include "models/sensors/sensor_model.hpp"

namespace hilgate::models {

struct ChannelErrors {
    double bias_sigma = 0.0;       // random constant
    double bias_percent = 0.0;     // random constant proportional to |truth| (scale-factor error), percent
    double bias_interval_s = 0.0;  // redraw interval of the constants, <= 0: once per run
    double markov_sigma = 0.0;     // slowly varying error (first-order Gauss-Markov)
    double markov_tau_s = 300.0;
    double noise_sigma = 0.0;    // fluctuation at the output
    double noise_percent = 0.0;  // fluctuation proportional to |truth|, percent
};

enum class LinkKind { none, first_order, second_order, pulse };
enum class Wrap { none, deg360, deg180 };

struct ChannelDynamics {
    LinkKind kind = LinkKind::none;
    double time_constant_s = 0.0;  // first order
    double omega_radps = 10.0;     // second order
    double zeta = 0.7;
    double pulse_period_s = 0.0;  // pulse
};

class Channel {
  public:
    Channel() = default;
    Channel(ChannelErrors errors, ChannelDynamics dynamics, Wrap wrap, std::uint64_t seed);
    // Dispatches once, to a body compiled for this channel's link and wrap: a call site always meets the same
    // channel, so the indirect call predicts perfectly where branches on the kind and wrap did not.
    void step(double truth, double dt_s) { step_(*this, truth, dt_s); }
    // Overrides the output fluctuation sigma (altitude-dependent sigma_H of the barometric altimeter).
    void set_noise_sigma(double sigma) { errors_.noise_sigma = sigma; }
    // Changes the link's dynamics (time constant or omega/zeta) without resetting its state.
    void set_time_constant(double time_constant_s);
    void set_second_order(double omega_radps, double zeta);
    Reference reference() const;
    double realisation() const { return realisation_; }
    double total_error() const { return realisation_ - reference_; }
    const ChannelErrors& errors() const { return errors_; }

  private:
    double noise_input_scale(double dt_s) { return dt_s == gain_dt_ ? noise_scale_ : new_noise_scale(dt_s); }
    double new_noise_scale(double dt_s);
    using StepFn = void (*)(Channel&, double, double);
    template <LinkKind K, Wrap W>
    static void step_as(Channel& c, double truth, double dt_s);
    static StepFn step_for(LinkKind kind, Wrap wrap);
    double emit(double truth, double constant, double slow, double noise_sigma);
    ChannelErrors errors_;
    ChannelDynamics dynamics_;
    Rng rng_;
    RandomConstant bias_, bias_rel_;
    GaussMarkov markov_;
    FirstOrderLag lag_ref_, lag_real_;
    SecondOrderLink link_ref_, link_real_;
    double noise_fraction_ = 0.0;  // noise_percent / 100
    StepFn step_ = step_for(LinkKind::none, Wrap::none);
    double gain_dt_ = -1.0;
    double noise_scale_ = 1.0;
    double since_pulse_s_ = 0.0;
    bool started_ = false;
    double last_truth_ = 0.0;  // unwrapped
    double reference_ = 0.0, realisation_ = 0.0, magnitude_ = 0.0;
};

// A model made of independent channels, one per output (most of the seed's sensors).
class ChannelSensor : public SensorModel {
  public:
    const std::vector<OutputInfo>& outputs() const override { return outputs_; }
    Reference reference(std::size_t i) const override { return channels_[i].reference(); }
    double realisation(std::size_t i) const override { return channels_[i].realisation(); }
    bool available(std::size_t i) const override { return available_[i]; }

  protected:
    void add_output(std::string name, std::string unit, const Channel& channel);
    std::vector<OutputInfo> outputs_;
    std::vector<Channel> channels_;
    std::vector<char> available_;
};

// Reads `<prefix>bias_sigma<unit>`, `<prefix>bias_percent`, `<prefix>bias_interval_s`,
// `<prefix>markov_sigma<unit>`,
// `<prefix>markov_tau_s`, `<prefix>noise_sigma<unit>`, `<prefix>noise_percent` (those a model declares).
ChannelErrors channel_errors(const Params& p, std::string_view prefix, std::string_view unit);
ChannelDynamics lag_or_pulse(double time_constant_s, double pulse_rate_hz);
double param(const Params& p, std::string_view name);

}  // namespace hilgate::models
