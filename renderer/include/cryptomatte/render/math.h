// Double-precision vectors, rays, boxes and affine maps. The analytic tests put edges exactly
// through pixel centres; doubles keep them there.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace cryptomatte::render {

struct Vec3 {
    double x = 0.0;
    double y = 0.0;
    double z = 0.0;

    constexpr Vec3() = default;
    constexpr Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}

    constexpr double operator[](int axis) const { return axis == 0 ? x : axis == 1 ? y : z; }
    friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

constexpr Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(const Vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
constexpr Vec3 operator*(double s, const Vec3& a) { return a * s; }
constexpr Vec3 operator*(const Vec3& a, const Vec3& b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
constexpr Vec3 operator/(const Vec3& a, double s) { return {a.x / s, a.y / s, a.z / s}; }
constexpr Vec3& operator+=(Vec3& a, const Vec3& b) { return a = a + b; }

constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalize(const Vec3& a) { return a / length(a); }
constexpr Vec3 min(const Vec3& a, const Vec3& b) {
    return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
constexpr Vec3 max(const Vec3& a, const Vec3& b) {
    return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
constexpr Vec3 lerp(const Vec3& a, const Vec3& b, double t) { return a + (b - a) * t; }

// A ray at one instant of the shutter. The direction is not normalised: world and object
// space then share the parameter t.
struct Ray {
    Vec3 origin;
    Vec3 direction;
    double time = 0.0;
};

struct Bounds3 {
    static constexpr double kInf = std::numeric_limits<double>::infinity();
    Vec3 lo{kInf, kInf, kInf};
    Vec3 hi{-kInf, -kInf, -kInf};

    bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
    void extend(const Vec3& p) {
        lo = min(lo, p);
        hi = max(hi, p);
    }
    void extend(const Bounds3& b) {
        lo = min(lo, b.lo);
        hi = max(hi, b.hi);
    }
    Vec3 centre() const { return (lo + hi) * 0.5; }
    Vec3 corner(int i) const {
        return {(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z};
    }
    int longest_axis() const {
        const Vec3 d = hi - lo;
        return d.x >= d.y && d.x >= d.z ? 0 : d.y >= d.z ? 1 : 2;
    }
    // Slab test over [0, t_max]. A NaN from a zero direction component leaves that slab open,
    // which is conservative.
    bool hit(const Vec3& origin, const Vec3& inverse_direction, double t_max) const {
        double t0 = 0.0;
        double t1 = t_max;
        for (int axis = 0; axis < 3; ++axis) {
            double near = (lo[axis] - origin[axis]) * inverse_direction[axis];
            double far = (hi[axis] - origin[axis]) * inverse_direction[axis];
            if (near > far) std::swap(near, far);
            t0 = near > t0 ? near : t0;
            t1 = far < t1 ? far : t1;
            if (t0 > t1) return false;
        }
        return true;
    }
};

// y = linear · x + offset.
struct Affine {
    double linear[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    Vec3 offset;

    Vec3 vector(const Vec3& v) const {
        return {linear[0][0] * v.x + linear[0][1] * v.y + linear[0][2] * v.z,
                linear[1][0] * v.x + linear[1][1] * v.y + linear[1][2] * v.z,
                linear[2][0] * v.x + linear[2][1] * v.y + linear[2][2] * v.z};
    }
    Vec3 point(const Vec3& p) const { return vector(p) + offset; }
    // linearᵀ · v: applied to an object-space normal by the world-to-object map, it gives the
    // world-space normal.
    Vec3 transposed_vector(const Vec3& v) const {
        return {linear[0][0] * v.x + linear[1][0] * v.y + linear[2][0] * v.z,
                linear[0][1] * v.x + linear[1][1] * v.y + linear[2][1] * v.z,
                linear[0][2] * v.x + linear[1][2] * v.y + linear[2][2] * v.z};
    }
};

}  // namespace cryptomatte::render
