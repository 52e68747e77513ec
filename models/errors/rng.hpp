#pragma once
// Deterministic random numbers: xoshiro256** seeded through splitmix64, and our own normal generator, so one
// seed gives bit-identical streams on every standard library (std::normal_distribution is
// implementation-defined).
#include <array>
#include <bit>
#include <cstdint>

namespace hilgate::models {

constexpr std::uint64_t splitmix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

// Mixes two seeds into one (for per-sensor, per-channel sub-streams).
constexpr std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b) {
    std::uint64_t s = a ^ (b * 0xD1B54A32D192ED03ULL + 0x8CB92BA72F3D8DD7ULL);
    splitmix64(s);
    return splitmix64(s);
}

// FNV-1a of a name, to derive a stable seed from a sensor's name.
constexpr std::uint64_t name_seed(const char* text, std::size_t size) {
    std::uint64_t h = 0xCBF29CE484222325ULL;
    for (std::size_t i = 0; i < size; ++i) h = (h ^ static_cast<unsigned char>(text[i])) * 0x100000001B3ULL;
    return h;
}

namespace detail {
// Ziggurat layers (128, Marsaglia & Tsang 2000) for 53-bit magnitudes: k = acceptance bounds, w = widths,
// f = densities at the layer edges. Built once, on first use.
struct ZigguratTables {
    static constexpr int kLayers = 128;
    std::array<std::uint64_t, kLayers> k{};
    std::array<double, kLayers> w{};
    std::array<double, kLayers> f{};
    ZigguratTables();
};
inline const ZigguratTables& ziggurat_tables() {
    static const ZigguratTables t;
    return t;
}
}  // namespace detail

class Rng {
  public:
    explicit Rng(std::uint64_t seed = 0) { reseed(seed); }
    void reseed(std::uint64_t seed);

    std::uint64_t next_u64() {
        const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
        const std::uint64_t t = s_[1] << 17;
        s_[2] ^= s_[0];
        s_[3] ^= s_[1];
        s_[1] ^= s_[2];
        s_[0] ^= s_[3];
        s_[2] ^= t;
        s_[3] = rotl(s_[3], 45);
        return result;
    }
    // Uniform on [0, 1) with 53 random bits.
    double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
    // Standard normal (ziggurat, 128 layers, Marsaglia & Tsang 2000). The rectangle test (~99 % of draws) is
    // inline; wedges and the tail are out of line.
    double normal() {
        const auto& t = *tables_;
        const std::uint64_t bits = next_u64();
        const unsigned layer = static_cast<unsigned>(bits & 0x7F);
        const std::uint64_t magnitude = bits >> 11;  // 53 bits
        if (magnitude < t.k[layer]) {
            // The sign is a coin flip: set it without a branch (half of all branches on it mispredict).
            const double x = static_cast<double>(magnitude) * t.w[layer];
            return std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) ^ ((bits & 0x80) << 56));
        }
        return normal_outside(bits);
    }
    double normal(double sigma) { return sigma * normal(); }

  private:
    static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
    double normal_outside(std::uint64_t bits);
    double normal_tail(bool negative);
    std::uint64_t s_[4]{};
    // Held, so a draw does not test the function-local static's guard.
    const detail::ZigguratTables* tables_ = &detail::ziggurat_tables();
};

}  // namespace hilgate::models
