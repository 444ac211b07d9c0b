// Pixel filters as small value types (pbrt's shape): radius(), evaluate(dx, dy) at an offset
// from the pixel centre in pixels, and integral(). One kernel weighs a sample for the beauty
// and for every Cryptomatte type alike, as the ranking filter requires.
#pragma once

#include <cmath>
#include <numbers>
#include <string>
#include <string_view>
#include <variant>

namespace cryptomatte::render {

// 1 over a width × width square, half-open ([-r, r)) so that a sample on a pixel border
// counts for exactly one pixel of a box of width 1.
struct BoxFilter {
    double width = 1.0;

    double radius() const { return 0.5 * width; }
    double evaluate(double dx, double dy) const {
        const double r = radius();
        return dx >= -r && dx < r && dy >= -r && dy < r ? 1.0 : 0.0;
    }
    double integral() const { return width * width; }
};

// Separable tent reaching 0 at width / 2.
struct TriangleFilter {
    double width = 2.0;

    double radius() const { return 0.5 * width; }
    double evaluate(double dx, double dy) const {
        const double r = radius();
        return std::max(0.0, 1.0 - std::abs(dx) / r) * std::max(0.0, 1.0 - std::abs(dy) / r);
    }
    double integral() const { return radius() * radius(); }
};

// Arnold's: radial, r² = (dx² + dy²) / (width/2)², k = exp(-2 r²) for r² <= 1, else 0.
struct GaussianFilter {
    double width = 2.0;

    double radius() const { return 0.5 * width; }
    double evaluate(double dx, double dy) const {
        const double r = radius();
        const double r2 = (dx * dx + dy * dy) / (r * r);
        return r2 <= 1.0 ? std::exp(-2.0 * r2) : 0.0;
    }
    // ∫ over the disc of radius R of exp(-2ρ²/R²) = (π R² / 2)(1 - e⁻²).
    double integral() const {
        const double r = radius();
        return 0.5 * std::numbers::pi * r * r * (1.0 - std::exp(-2.0));
    }
};

// Cycles': separable, k(x) = 0.35875 - 0.48829 cos v + 0.14128 cos 2v - 0.01168 cos 3v with
// v = 2π(x / (2W) + 1/2), for |x| <= W: so the radius is the width itself.
struct BlackmanHarrisFilter {
    double width = 1.5;

    double radius() const { return width; }
    double evaluate(double dx, double dy) const { return lobe(dx) * lobe(dy); }
    // The cosines integrate to 0 over their whole periods.
    double integral() const {
        const double line = 0.35875 * 2.0 * width;
        return line * line;
    }

private:
    // Of |x|, so the kernel is symmetric to the last bit.
    double lobe(double x) const {
        x = std::abs(x);
        if (x > width) return 0.0;
        const double v = 2.0 * std::numbers::pi * (x / (2.0 * width) + 0.5);
        return 0.35875 - 0.48829 * std::cos(v) + 0.14128 * std::cos(2.0 * v) -
               0.01168 * std::cos(3.0 * v);
    }
};

using Filter = std::variant<BoxFilter, TriangleFilter, GaussianFilter, BlackmanHarrisFilter>;

inline double filter_radius(const Filter& f) {
    return std::visit([](const auto& k) { return k.radius(); }, f);
}
inline double filter_evaluate(const Filter& f, double dx, double dy) {
    return std::visit([&](const auto& k) { return k.evaluate(dx, dy); }, f);
}
inline double filter_integral(const Filter& f) {
    return std::visit([](const auto& k) { return k.integral(); }, f);
}

// "box", "triangle", "gaussian" or "blackman_harris" with a width > 0; throws Error naming
// the accepted values.
Filter make_filter(std::string_view type, double width);
// The filter's default width when none is given.
double default_filter_width(std::string_view type);
// e.g. "gaussian 2"
std::string describe(const Filter& filter);

}  // namespace cryptomatte::render
