#pragma once
// One-entry memos of pure functions, keyed on the bits of their arguments: a truth source in steady flight
// (constant heading, level, constant speed) asks for the same sines, powers and arc tangents step after step.
// A hit returns exactly what the call would; bits, not ==, so -0.0 and +0.0 (whose sines differ) are apart.
#include <bit>
#include <cmath>
#include <cstdint>

namespace hilgate::models {

class SinCosMemo {
  public:
    void update(double angle_rad) {
        const auto key = std::bit_cast<std::uint64_t>(angle_rad);
        if (key == key_) return;
        key_ = key;
        sin_ = std::sin(angle_rad);
        cos_ = std::cos(angle_rad);
    }
    double sin() const { return sin_; }
    double cos() const { return cos_; }

  private:
    std::uint64_t key_ = 0;  // +0.0, whose sine and cosine are exactly 0 and 1
    double sin_ = 0.0, cos_ = 1.0;
};

// f(x) for a pure function f.
template <double (*F)(double)>
class Memo {
  public:
    double operator()(double x) {
        const auto key = std::bit_cast<std::uint64_t>(x);
        if (valid_ && key == key_) return value_;
        valid_ = true;
        key_ = key;
        value_ = F(x);
        return value_;
    }

  private:
    std::uint64_t key_ = 0;
    double value_ = 0.0;
    bool valid_ = false;
};

// f(y, x) for a pure function f of two arguments.
template <double (*F)(double, double)>
class Memo2 {
  public:
    double operator()(double y, double x) {
        const auto ky = std::bit_cast<std::uint64_t>(y), kx = std::bit_cast<std::uint64_t>(x);
        if (valid_ && ky == ky_ && kx == kx_) return value_;
        valid_ = true;
        ky_ = ky;
        kx_ = kx;
        value_ = F(y, x);
        return value_;
    }

  private:
    std::uint64_t ky_ = 0, kx_ = 0;
    double value_ = 0.0;
    bool valid_ = false;
};

// The standard library's functions are not addressable: wrappers to memoise.
inline double atan2_rad(double y, double x) {
    return std::atan2(y, x);
}
inline double atan_rad(double x) {
    return std::atan(x);
}

}  // namespace hilgate::models
