// The seed's ranges, one row each, with the sentence they come from; grading reads only this table.
#include <array>
#include <limits>

#include "bridge/identify/grading.hpp"

namespace hilgate::identify {

std::span<const SeedRange> seed_ranges() {
    // clang-format off
    static constexpr std::array kRanges{
        SeedRange{"air_data", "pressure_altitude_m", "omega_radps", 10.0, 15.0,
                  "3.3: each is a second-order link ... with omega_H = 10...15 s^-1, zeta_H = 0.7...0.8"},
        SeedRange{"air_data", "pressure_altitude_m", "zeta", 0.7, 0.8,
                  "3.3: each is a second-order link ... with omega_H = 10...15 s^-1, zeta_H = 0.7...0.8"},
        SeedRange{"air_data", "cas_mps", "omega_radps", 10.0, 15.0,
                  "3.3: omega_H = 10...15 s^-1, zeta_H = 0.7...0.8; same form for V_pr"},
        SeedRange{"air_data", "cas_mps", "zeta", 0.7, 0.8,
                  "3.3: omega_H = 10...15 s^-1, zeta_H = 0.7...0.8; same form for V_pr"},
        SeedRange{"baro_altimeter", "altitude_m", "time_constant_s", 0.1, 60.0,
                  "3.10: T_bv = inertia of the static line, from fractions of a second to tens of seconds"},
        SeedRange{"short_range_nav", "range_m", "white_sigma", 0.0, 200.0,
                  "3.5: accuracy of modern systems: sigma_D ~ 200 m"},
        SeedRange{"short_range_nav", "azimuth_deg", "white_sigma", 0.0, 0.2,
                  "3.5: accuracy of modern systems: sigma_A = 0.1...0.2 deg"},
        SeedRange{"inter_aircraft", "slant_range_m", "noise_percent", 0.0, 2.0,
                  "3.7: r.m.s. errors: range 2 % of the measured range; sight angles up to 1 deg"},
        SeedRange{"inter_aircraft", "sight_course_angle_deg", "white_sigma", 0.0, 1.0,
                  "3.7: r.m.s. errors: range 2 % of the measured range; sight angles up to 1 deg"},
        SeedRange{"doppler", "ground_speed_mps", "bias_percent", -0.5, 0.5,
                  "3.4: ground-speed error usually does not exceed a few tenths of a percent"},
        SeedRange{"doppler", "drift_angle_deg", "bias", -0.5, 0.5,
                  "3.4: drift-angle error a few tenths of a degree"},
    };
    // clang-format on
    return kRanges;
}

std::string_view to_string(Verdict v) {
    switch (v) {
        case Verdict::pass:
            return "PASS";
        case Verdict::marginal:
            return "MARGINAL";
        case Verdict::fail:
            return "FAIL";
    }
    return "FAIL";
}

Grade grade_model(std::string parameter, std::string quantity, const Estimate& e, double expected,
                  double relative_floor) {
    Grade g{
        std::move(parameter), std::move(quantity), "model", e.value, expected, {}, {}, Verdict::pass, 0, ""};
    const double tolerance = std::max(1.96 * e.std_error, relative_floor * std::abs(expected));
    const double off = std::abs(e.value - expected);
    g.margin = tolerance - off;
    g.verdict = off <= tolerance ? Verdict::pass : off <= 2 * tolerance ? Verdict::marginal : Verdict::fail;
    g.source = "the configured model";
    return g;
}

Grade grade_seed(std::string parameter, const Estimate& e, const SeedRange& r) {
    Grade g{std::move(parameter), std::string(r.parameter), "seed", e.value, {}, r.lo, r.hi, Verdict::pass, 0,
            std::string(r.source)};
    g.margin = std::min(e.value - r.lo, r.hi - e.value);
    g.verdict = g.margin >= 0                     ? Verdict::pass
                : -g.margin <= 1.96 * e.std_error ? Verdict::marginal
                                                  : Verdict::fail;
    return g;
}

}  // namespace hilgate::identify
