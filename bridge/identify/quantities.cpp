#include "bridge/identify/quantities.hpp"

#include <cmath>

#include "bridge/identify/identify.hpp"

namespace hilgate::identify {
namespace {

Estimate scaled(const Estimate& e, double k) {
    return {e.value * k, std::abs(e.std_error * k), std::min(e.ci_low * k, e.ci_high * k),
            std::max(e.ci_low * k, e.ci_high * k)};
}

// The sigma-against-truth fit's coefficients, under the bench's names for them.
void sigma_fit_quantities(const OutputReport& r, std::vector<Quantity>& out) {
    const auto& fit = *r.errors.sigma_vs_truth;
    const ChannelKeys* k = r.spec.keys;
    if (k->sigma_degree == 2 && fit.coeff.size() == 3) {
        out.push_back({"sigma_h0", fit.coeff[0], "sigma_h0_m"});
        out.push_back({"sigma_a_per_km", fit.coeff[1], "sigma_a_m_per_km"});
        out.push_back({"sigma_b_per_km2", fit.coeff[2], "sigma_b_m_per_km2"});
    } else if (k->sigma_degree == 1 && fit.coeff.size() == 2) {
        out.push_back({"noise_sigma0", fit.coeff[0], std::string(k->noise_sigma)});
        out.push_back(
            {"noise_percent", scaled(fit.coeff[1], 100.0 / k->x_scale), std::string(k->noise_percent)});
    }
}

}  // namespace

std::vector<Quantity> quantities(const OutputReport& r) {
    std::vector<Quantity> out;
    const ChannelKeys* k = r.spec.keys;
    auto key = [&](std::string_view ChannelKeys::*member) {
        return k ? std::string(k->*member) : std::string();
    };
    const Dynamics& d = r.dynamics;
    if (d.time_constant_s)
        out.push_back({"time_constant_s", *d.time_constant_s, key(&ChannelKeys::time_constant)});
    if (d.omega_radps) out.push_back({"omega_radps", *d.omega_radps, key(&ChannelKeys::omega)});
    if (d.zeta) out.push_back({"zeta", *d.zeta, key(&ChannelKeys::zeta)});
    if (d.identifiable) out.push_back({"delay_s", d.delay_s, ""});
    const ErrorModel& e = r.errors;
    out.push_back({"bias", e.bias, ""});
    if (e.scale_factor) {
        out.push_back({"scale_factor", *e.scale_factor, ""});
        out.push_back({"bias_percent", scaled(*e.scale_factor, 100.0), key(&ChannelKeys::bias_percent)});
    }
    const bool binned = k && k->sigma_degree > 0 && e.sigma_vs_truth;
    out.push_back({"white_sigma", e.white_sigma, binned ? "" : key(&ChannelKeys::noise_sigma)});
    if (e.gm_sigma) out.push_back({"gm_sigma", *e.gm_sigma, key(&ChannelKeys::markov_sigma)});
    if (e.gm_tau_s) out.push_back({"gm_tau_s", *e.gm_tau_s, key(&ChannelKeys::markov_tau)});
    if (binned) sigma_fit_quantities(r, out);
    return out;
}

}  // namespace hilgate::identify
