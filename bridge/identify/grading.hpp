#pragma once
// Grading an identified parameter against the configured model's value and against the seed's range. The
// seed's ranges are one data table (seed_ranges.cpp) with the sentence each comes from.
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "bridge/identify/dynamics.hpp"

namespace hilgate::identify {

struct SeedRange {
    std::string_view type;    // sensor type (registry name)
    std::string_view output;  // the type's output
    std::string_view
        parameter;  // the identified quantity (time_constant_s, omega_radps, zeta, white_sigma, ...)
    double lo, hi;
    std::string_view source;  // the seed's sentence (shared/reference/seed-models.md)
};
std::span<const SeedRange> seed_ranges();

enum class Verdict { pass, marginal, fail };
std::string_view to_string(Verdict v);

struct Grade {
    std::string parameter;  // the bench's key where there is one (altitude_omega_radps), else the quantity
    std::string quantity;   // omega_radps, zeta, white_sigma, ...
    std::string against;    // "model" or "seed"
    double value = 0;
    std::optional<double> expected;            // against the model
    std::optional<double> range_lo, range_hi;  // against the seed
    Verdict verdict = Verdict::pass;
    double margin = 0;  // positive: inside by this much (units of the parameter); negative: outside
    std::string source;
};

// PASS within max(1.96 SE, floor * |expected|) of the configured value, MARGINAL within twice that.
Grade grade_model(std::string parameter, std::string quantity, const Estimate& e, double expected,
                  double relative_floor);
// PASS inside the range, MARGINAL outside by at most 1.96 SE, FAIL beyond.
Grade grade_seed(std::string parameter, const Estimate& e, const SeedRange& range);

}  // namespace hilgate::identify
