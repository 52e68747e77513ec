#include "models/errors/rng.hpp"

#include <array>
#include <cmath>

namespace hilgate::models {
namespace {

constexpr double kR = 3.442619855899;  // start of the tail for 128 layers
constexpr double kArea = 9.91256303526217e-3;

}  // namespace

detail::ZigguratTables::ZigguratTables() {
    constexpr double m = 9007199254740992.0;  // 2^53: we draw 53-bit magnitudes
    double dn = kR;
    double tn = dn;
    const double q = kArea / std::exp(-0.5 * dn * dn);
    k[0] = static_cast<std::uint64_t>((dn / q) * m);
    k[1] = 0;
    w[0] = q / m;
    w[kLayers - 1] = dn / m;
    f[0] = 1.0;
    f[kLayers - 1] = std::exp(-0.5 * dn * dn);
    for (int i = kLayers - 2; i >= 1; --i) {
        dn = std::sqrt(-2.0 * std::log(kArea / dn + std::exp(-0.5 * dn * dn)));
        k[i + 1] = static_cast<std::uint64_t>((dn / tn) * m);
        tn = dn;
        f[i] = std::exp(-0.5 * dn * dn);
        w[i] = dn / m;
    }
}

void Rng::reseed(std::uint64_t seed) {
    std::uint64_t sm = seed;
    for (auto& word : s_) word = splitmix64(sm);
}

double Rng::normal_tail(bool negative) {
    double x = 0.0;
    double y = 0.0;
    do {
        x = -std::log(1.0 - uniform()) / kR;
        y = -std::log(1.0 - uniform());
    } while (y + y < x * x);
    return negative ? -(kR + x) : kR + x;
}

// A draw outside its layer's rectangle: the base layer's tail, or the wedge test; a rejected draw starts
// over.
double Rng::normal_outside(std::uint64_t bits) {
    const auto& t = *tables_;
    for (;;) {
        const int layer = static_cast<int>(bits & 0x7F);
        const bool negative = (bits & 0x80) != 0;
        const std::uint64_t magnitude = bits >> 11;
        const double x = static_cast<double>(magnitude) * t.w[static_cast<std::size_t>(layer)];
        if (magnitude < t.k[static_cast<std::size_t>(layer)]) return negative ? -x : x;
        if (layer == 0) return normal_tail(negative);
        const double fx = std::exp(-0.5 * x * x);
        const auto i = static_cast<std::size_t>(layer);
        if (t.f[i] + uniform() * (t.f[i - 1] - t.f[i]) < fx) return negative ? -x : x;
        bits = next_u64();
    }
}

}  // namespace hilgate::models
