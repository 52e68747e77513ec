#include "bridge/identify/identify.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "bridge/identify/quantities.hpp"

namespace hilgate::identify {
namespace {

constexpr std::size_t kMinSamples = 200;

double settle_time(const Dynamics& d, double ts) {
    if (d.time_constant_s) return d.time_constant_s->value;
    if (d.omega_radps && d.zeta) return 1 / (d.zeta->value * d.omega_radps->value);
    return ts;
}

double relative_floor(std::string_view quantity) {
    if (quantity == "gm_sigma") return 0.15;
    if (quantity == "gm_tau_s") return 0.25;
    if (quantity == "time_constant_s" || quantity == "omega_radps" || quantity == "zeta") return 0.03;
    return 0.10;
}

void grade(OutputReport& r) {
    const auto list = quantities(r);
    if (r.spec.keys && r.spec.configured)
        for (const auto& q : list) {
            if (q.key.empty()) continue;
            const auto it = r.spec.configured->find(q.key);
            if (it == r.spec.configured->end()) continue;
            r.grades.push_back(grade_model(q.key, q.name, q.estimate, it->second, relative_floor(q.name)));
        }
    for (const auto& range : seed_ranges()) {
        if (range.type != r.spec.type || range.output != r.spec.output) continue;
        for (const auto& q : list)
            if (q.name == range.parameter)
                r.grades.push_back(grade_seed(q.key.empty() ? q.name : q.key, q.estimate, range));
    }
}

void check_series(const Series& s) {
    if (s.y.size() != s.truth.size())
        throw std::invalid_argument("the output and its truth differ in length");
    if (s.y.size() < kMinSamples)
        throw std::invalid_argument(
            fmt::format("record too short: {} samples, identify needs at least {}", s.y.size(), kMinSamples));
    if (!(s.ts > 0)) throw std::invalid_argument("the sample interval is not positive");
    const auto [lo, hi] = std::minmax_element(s.y.begin(), s.y.end());
    if (*hi - *lo <= 0)
        throw std::invalid_argument(fmt::format("constant signal: every sample is {:g}", *lo));
}

}  // namespace

OutputReport identify_output(const ChannelSpec& spec, const Series& s) {
    check_series(s);
    OutputReport r;
    r.spec = spec;
    r.ts = s.ts;
    r.samples = s.y.size();
    const int order = spec.order ? spec.order : spec.keys ? spec.keys->order : 0;
    r.dynamics = identify_dynamics(s.truth, s.y, s.ts, order);
    r.model = simulate_link(r.dynamics, s.truth);
    ErrorOptions eo;
    eo.settle_s = settle_time(r.dynamics, s.ts);
    if (spec.keys) eo.sigma_degree = spec.keys->sigma_degree, eo.x_scale = spec.keys->x_scale;
    r.errors = identify_errors(s.truth, s.y, r.model, s.ts, eo);
    r.allan = overlapping_adev(
        spec.raw ? std::span<const double>(s.y) : std::span<const double>(r.errors.residual), s.ts);
    r.terms = read_noise_terms(r.allan, static_cast<double>(s.y.size()) * s.ts);
    if (!r.dynamics.identifiable) r.warnings.push_back(r.dynamics.reason);
    for (const auto& w : r.errors.warnings) r.warnings.push_back(w);
    for (const auto& w : r.terms.warnings) r.warnings.push_back(w);
    r.measured = s.y;
    grade(r);
    return r;
}

}  // namespace hilgate::identify
