#include "models/sensors/channel.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "models/truth/wgs84.hpp"

namespace hilgate::models {

Channel::Channel(ChannelErrors errors, ChannelDynamics dynamics, Wrap wrap, std::uint64_t seed)
    : errors_(errors),
      dynamics_(dynamics),
      rng_(seed),
      bias_(errors.bias_sigma, errors.bias_interval_s),
      bias_rel_(errors.bias_percent / 100.0, errors.bias_interval_s),
      markov_(errors.markov_sigma, errors.markov_tau_s),
      lag_ref_(dynamics.time_constant_s),
      lag_real_(dynamics.time_constant_s),
      link_ref_(dynamics.omega_radps, dynamics.zeta),
      link_real_(dynamics.omega_radps, dynamics.zeta),
      noise_fraction_(errors.noise_percent / 100.0),
      step_(step_for(dynamics.kind, wrap)) {}

Reference Channel::reference() const {
    const double noise = errors_.noise_sigma + errors_.noise_percent / 100.0 * magnitude_;
    const double relative = errors_.bias_percent / 100.0 * magnitude_;
    return {reference_, std::sqrt(errors_.bias_sigma * errors_.bias_sigma + relative * relative +
                                  errors_.markov_sigma * errors_.markov_sigma + noise * noise)};
}

void Channel::set_time_constant(double time_constant_s) {
    if (time_constant_s == dynamics_.time_constant_s) return;
    dynamics_.time_constant_s = time_constant_s;
    lag_ref_.set_time_constant(time_constant_s);
    lag_real_.set_time_constant(time_constant_s);
    gain_dt_ = -1.0;
}

void Channel::set_second_order(double omega_radps, double zeta) {
    if (omega_radps == dynamics_.omega_radps && zeta == dynamics_.zeta) return;
    dynamics_.omega_radps = omega_radps;
    dynamics_.zeta = zeta;
    link_ref_.set_dynamics(omega_radps, zeta);
    link_real_.set_dynamics(omega_radps, zeta);
    gain_dt_ = -1.0;
}

double Channel::new_noise_scale(double dt_s) {
    gain_dt_ = dt_s;
    double gain = 1.0;
    if (dynamics_.kind == LinkKind::first_order && dynamics_.time_constant_s > 0.0)
        gain = lag_noise_gain(lag_real_.pole(dt_s));
    else if (dynamics_.kind == LinkKind::second_order)
        gain = second_order_noise_gain(link_real_, dt_s);
    noise_scale_ = gain > 0.0 ? 1.0 / std::sqrt(gain) : 1.0;
    return noise_scale_;
}

namespace {
template <Wrap W>
double wrapped(double deg) {
    if constexpr (W == Wrap::deg360) return wgs84::wrap_360(deg);
    if constexpr (W == Wrap::deg180) return wgs84::wrap_180(deg);
    return deg;
}
}  // namespace

// Output of the pass-through and pulse forms: truth plus every error term.
inline double Channel::emit(double truth, double constant, double slow, double noise_sigma) {
    return truth + constant + slow + (noise_sigma > 0.0 ? rng_.normal(noise_sigma) : 0.0);
}

template <LinkKind K, Wrap W>
void Channel::step_as(Channel& c, double truth, double dt_s) {
    // Angles are followed unwrapped so a lag does not sweep through 0/360.
    if constexpr (W != Wrap::none)
        if (c.started_) truth = c.last_truth_ + wgs84::wrap_180(truth - c.last_truth_);
    c.last_truth_ = truth;
    const double magnitude = std::abs(truth);
    const double constant = c.bias_.step(dt_s, c.rng_) + c.bias_rel_.step(dt_s, c.rng_) * magnitude;
    const double slow = c.markov_.step(dt_s, c.rng_);
    const double noise_sigma = c.errors_.noise_sigma + c.noise_fraction_ * magnitude;
    c.magnitude_ = magnitude;
    double ref = truth;
    double real = truth;
    if constexpr (K == LinkKind::none) {
        real = c.emit(truth, constant, slow, noise_sigma);
    } else if constexpr (K == LinkKind::pulse) {
        c.since_pulse_s_ += dt_s;
        // Between reply pulses the output (and its reference) holds the last pulse's value.
        if (c.started_ && c.since_pulse_s_ < c.dynamics_.pulse_period_s) return;
        c.since_pulse_s_ = c.started_ ? std::fmod(c.since_pulse_s_, c.dynamics_.pulse_period_s) : 0.0;
        real = c.emit(truth, constant, slow, noise_sigma);
    } else if constexpr (K == LinkKind::first_order) {
        const double w = noise_sigma > 0.0 ? c.rng_.normal(noise_sigma * c.noise_input_scale(dt_s)) : 0.0;
        ref = c.lag_ref_.step(truth, dt_s);
        if (!c.lag_real_.primed()) c.lag_real_.reset(truth + constant + slow);
        real = c.lag_real_.step(truth + constant + slow + w, dt_s);
    } else {
        const double w = noise_sigma > 0.0 ? c.rng_.normal(noise_sigma * c.noise_input_scale(dt_s)) : 0.0;
        ref = c.link_ref_.step(truth, dt_s);
        if (!c.link_real_.primed()) c.link_real_.reset(truth + constant + slow);
        real = c.link_real_.step(truth + constant + slow + w, dt_s);
    }
    c.started_ = true;
    c.reference_ = wrapped<W>(ref);
    c.realisation_ = wrapped<W>(real);
}

Channel::StepFn Channel::step_for(LinkKind kind, Wrap wrap) {
    static constexpr StepFn table[4][3] = {
        {step_as<LinkKind::none, Wrap::none>, step_as<LinkKind::none, Wrap::deg360>,
         step_as<LinkKind::none, Wrap::deg180>},
        {step_as<LinkKind::first_order, Wrap::none>, step_as<LinkKind::first_order, Wrap::deg360>,
         step_as<LinkKind::first_order, Wrap::deg180>},
        {step_as<LinkKind::second_order, Wrap::none>, step_as<LinkKind::second_order, Wrap::deg360>,
         step_as<LinkKind::second_order, Wrap::deg180>},
        {step_as<LinkKind::pulse, Wrap::none>, step_as<LinkKind::pulse, Wrap::deg360>,
         step_as<LinkKind::pulse, Wrap::deg180>}};
    return table[static_cast<int>(kind)][static_cast<int>(wrap)];
}

void ChannelSensor::add_output(std::string name, std::string unit, const Channel& channel) {
    outputs_.push_back({std::move(name), std::move(unit)});
    channels_.push_back(channel);
    available_.push_back(1);
}

double param(const Params& p, std::string_view name) {
    const auto it = p.find(name);
    if (it == p.end())
        throw std::invalid_argument("internal: parameter '" + std::string(name) + "' not declared");
    return it->second;
}

ChannelErrors channel_errors(const Params& p, std::string_view prefix, std::string_view unit) {
    auto get = [&](std::string_view key, double fallback) {
        std::string name = std::string(prefix) + std::string(key);
        if (!key.ends_with("_s") && !key.ends_with("percent")) name += unit;
        const auto it = p.find(name);
        return it == p.end() ? fallback : it->second;
    };
    ChannelErrors e;
    e.bias_sigma = get("bias_sigma", 0.0);
    e.bias_percent = get("bias_percent", 0.0);
    e.bias_interval_s = get("bias_interval_s", 0.0);
    e.markov_sigma = get("markov_sigma", 0.0);
    e.markov_tau_s = get("markov_tau_s", 300.0);
    e.noise_sigma = get("noise_sigma", 0.0);
    e.noise_percent = get("noise_percent", 0.0);
    return e;
}

ChannelDynamics lag_or_pulse(double time_constant_s, double pulse_rate_hz) {
    ChannelDynamics d;
    if (pulse_rate_hz > 0.0) {
        d.kind = LinkKind::pulse;
        d.pulse_period_s = 1.0 / pulse_rate_hz;
    } else {
        d.kind = LinkKind::first_order;
        d.time_constant_s = time_constant_s;
    }
    return d;
}

}  // namespace hilgate::models
