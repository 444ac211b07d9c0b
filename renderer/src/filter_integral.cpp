#include <cryptomatte/render/filter_integral.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cryptomatte::render {

namespace {

// 8-point Gauss–Legendre on [0, 1].
constexpr double kNodes[8] = {0.019855071751231912, 0.10166676129318664, 0.2372337950418355,
                              0.4082826787521751,   0.5917173212478248,  0.7627662049581645,
                              0.8983332387068134,   0.9801449282487681};
constexpr double kWeights[8] = {0.050614268145188344, 0.11119051722668717, 0.15685332293894352,
                                0.18134189168918088,  0.18134189168918088, 0.15685332293894352,
                                0.11119051722668717,  0.050614268145188344};

// 2- to 5-point Gauss–Legendre on [0, 1]: kShortNodes[n - 2], kShortWeights[n - 2].
constexpr double kShortNodes[4][5] = {
    {0.21132486540518713, 0.7886751345948129},
    {0.1127016653792583, 0.5, 0.8872983346207417},
    {0.06943184420297371, 0.33000947820757187, 0.6699905217924281, 0.9305681557970262},
    {0.04691007703066802, 0.23076534494715845, 0.5, 0.7692346550528415, 0.9530899229693319}};
constexpr double kShortWeights[4][5] = {
    {0.5, 0.5},
    {0.2777777777777778, 0.4444444444444444, 0.2777777777777778},
    {0.17392742256872684, 0.3260725774312731, 0.3260725774312731, 0.17392742256872684},
    {0.11846344252809471, 0.2393143352496831, 0.2844444444444445, 0.2393143352496831, 0.11846344252809471}};

template <typename F>
double gauss_legendre_short(int n, double t0, double t1, F&& f) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += kShortWeights[n - 2][i] * f(t0 + (t1 - t0) * kShortNodes[n - 2][i]);
    return sum * (t1 - t0);
}

template <typename F>
double gauss_legendre(double t0, double t1, F&& f) {
    double sum = 0.0;
    for (int i = 0; i < 8; ++i) sum += kWeights[i] * f(t0 + (t1 - t0) * kNodes[i]);
    return sum * (t1 - t0);
}

double integrate_box(const BoxFilter& k, const ConvexPolygon& polygon, const Point2& c) {
    const double r = k.radius();
    return clip_to_rectangle(polygon, c.x - r, c.y - r, c.x + r, c.y + r).area();
}

double integrate_triangle(const TriangleFilter& k, const ConvexPolygon& polygon, const Point2& c) {
    const double r = k.radius();
    const ConvexPolygon inside = clip_to_rectangle(polygon, c.x - r, c.y - r, c.x + r, c.y + r);
    if (inside.empty()) return 0.0;
    auto tent = [&](const Point2& p) {
        return (1.0 - std::abs(p.x - c.x) / r) * (1.0 - std::abs(p.y - c.y) / r);
    };
    double sum = 0.0;
    ConvexPolygon left, right, quadrant[4];
    split(inside, {-1.0, 0.0, c.x}, left, right);
    split(left, {0.0, -1.0, c.y}, quadrant[0], quadrant[1]);
    split(right, {0.0, -1.0, c.y}, quadrant[2], quadrant[3]);
    for (const ConvexPolygon& q : quadrant) {
        if (q.empty()) continue;
        // Within a quadrant the tent is bilinear: the midpoints of a triangle's edges
        // integrate it exactly.
        for (int i = 1; i + 1 < q.size(); ++i) {
            const Point2& a = q[0];
            const Point2& b = q[i];
            const Point2& d = q[i + 1];
            const double area = 0.5 * ((b.x - a.x) * (d.y - a.y) - (b.y - a.y) * (d.x - a.x));
            const Point2 ab{0.5 * (a.x + b.x), 0.5 * (a.y + b.y)};
            const Point2 bd{0.5 * (b.x + d.x), 0.5 * (b.y + d.y)};
            const Point2 da{0.5 * (d.x + a.x), 0.5 * (d.y + a.y)};
            sum += area * (tent(ab) + tent(bd) + tent(da)) / 3.0;
        }
    }
    return sum;
}

double integrate_gaussian(const GaussianFilter& k, const ConvexPolygon& polygon, const Point2& c) {
    const double r = k.radius();
    const double r2 = r * r;
    // F(ρ) / ρ², with F(ρ) = ∫₀^ρ exp(−2s²/R²) s ds = (R²/4)(1 − exp(−2ρ²/R²)); 1/2 at 0.
    auto f_over_rho2 = [&](double rho2) {
        return rho2 > 0.0 ? -0.25 * r2 * std::expm1(-2.0 * rho2 / r2) / rho2 : 0.5;
    };
    const double outside = 0.25 * r2 * (1.0 - std::exp(-2.0));  // F(R)
    // A polygon wholly outside the circle (its box misses it) weighs nothing: its angles sum
    // to 0.
    double x0, y0, x1, y1;
    polygon.bounds(x0, y0, x1, y1);
    const double gx = std::max({x0 - c.x, 0.0, c.x - x1}), gy = std::max({y0 - c.y, 0.0, c.y - y1});
    if (gx * gx + gy * gy >= r2) return 0.0;
    double sum = 0.0;
    const int n = polygon.size();
    for (int i = 0; i < n; ++i) {
        const Point2 a{polygon[i].x - c.x, polygon[i].y - c.y};
        const Point2& q = polygon[i + 1 == n ? 0 : i + 1];
        const Point2 b{q.x - c.x, q.y - c.y};
        const double cross = a.x * b.y - a.y * b.x;
        if (cross == 0.0) continue;  // the edge's line passes through the centre: no angle
        const Point2 e{b.x - a.x, b.y - a.y};
        // |a + t e|² = R² where the edge crosses the circle.
        const double qa = e.x * e.x + e.y * e.y;
        const double qb = a.x * e.x + a.y * e.y;
        const double qc = a.x * a.x + a.y * a.y - r2;
        double cuts[4] = {0.0, 0.0, 0.0, 1.0};
        int count = 1;
        const double disc = qb * qb - qa * qc;
        if (disc > 0.0) {
            const double root = std::sqrt(disc);
            for (double t : {(-qb - root) / qa, (-qb + root) / qa})
                if (t > 0.0 && t < 1.0) cuts[count++] = t;
        }
        cuts[count] = 1.0;
        for (int s = 0; s < count; ++s) {
            const double t0 = cuts[s], t1 = cuts[s + 1];
            if (t1 <= t0) continue;
            const double tm = 0.5 * (t0 + t1);
            const Point2 m{a.x + tm * e.x, a.y + tm * e.y};
            if (m.x * m.x + m.y * m.y >= r2) {
                const Point2 p0{a.x + t0 * e.x, a.y + t0 * e.y};
                const Point2 p1{a.x + t1 * e.x, a.y + t1 * e.y};
                sum += outside * std::atan2(p0.x * p1.y - p0.y * p1.x, p0.x * p1.x + p0.y * p1.y);
            } else {
                // Pieces no longer than 1.5 R, with fewer points on short ones: the error of n
                // points falls as (length / R)^2n, and these keep each under 1e-7 of the
                // pixel's weight. tests/test_renderer_scanline.cpp measures the whole, within
                // 1e-6 from R = 0.5 up.
                const double length = (t1 - t0) * std::sqrt(qa);
                const int pieces = std::max(1, int(std::ceil(length / (1.5 * r))));
                const double relative = length / pieces / r;
                const int points = relative < 0.18 ? 2 : relative < 0.63 ? 3 : relative < 1.0 ? 4 : 5;
                for (int k = 0; k < pieces; ++k) {
                    const double u0 = t0 + (t1 - t0) * k / pieces, u1 = t0 + (t1 - t0) * (k + 1) / pieces;
                    sum += cross * gauss_legendre_short(points, u0, u1, [&](double t) {
                               const double x = a.x + t * e.x, y = a.y + t * e.y;
                               return f_over_rho2(x * x + y * y);
                           });
                }
            }
        }
    }
    return sum;
}

double integrate_blackman_harris(const BlackmanHarrisFilter& k, const ConvexPolygon& polygon,
                                 const Point2& c) {
    const double w = k.radius();
    const ConvexPolygon inside = clip_to_rectangle(polygon, c.x - w, c.y - w, c.x + w, c.y + w);
    // One lobe as cosines of x (filter.h's form, unfolded): analytic inside the square. The
    // multiple angles come from one sine and cosine by Chebyshev's recurrences.
    constexpr double a[4] = {0.35875, 0.48829, 0.14128, 0.01168};
    const double f = std::numbers::pi / w;
    auto lobe = [&](double x) {
        const double c1 = std::cos(f * x);
        const double c2 = 2 * c1 * c1 - 1, c3 = c1 * (2 * c2 - 1);
        return a[0] + a[1] * c1 + a[2] * c2 + a[3] * c3;
    };
    auto lobe_integral = [&](double x) {
        const double s1 = std::sin(f * x), c1 = std::cos(f * x);
        const double s2 = 2 * s1 * c1, s3 = s1 * (3 - 4 * s1 * s1);
        return a[0] * x + (a[1] * s1 + a[2] * s2 / 2 + a[3] * s3 / 3) / f;
    };
    double sum = 0.0;
    const int n = inside.size();
    for (int i = 0; i < n; ++i) {
        const Point2 p{inside[i].x - c.x, inside[i].y - c.y};
        const Point2& q0 = inside[i + 1 == n ? 0 : i + 1];
        const Point2 q{q0.x - c.x, q0.y - c.y};
        const double dy = q.y - p.y;
        if (dy == 0.0) continue;
        // Pieces of at most 2 pixels: measured within 5e-8 of the pixel's weight (1.16).
        const int pieces = std::max(1, int(std::ceil(0.5 * std::hypot(q.x - p.x, dy))));
        for (int s = 0; s < pieces; ++s)
            sum += dy * gauss_legendre(double(s) / pieces, double(s + 1) / pieces, [&](double t) {
                       return lobe_integral(p.x + t * (q.x - p.x)) * lobe(p.y + t * dy);
                   });
    }
    return sum;
}

}  // namespace

double integrate_filter(const Filter& filter, const ConvexPolygon& polygon, const Point2& centre) {
    if (polygon.empty()) return 0.0;
    return std::visit(
        [&](const auto& k) {
            using K = std::decay_t<decltype(k)>;
            if constexpr (std::is_same_v<K, BoxFilter>) return integrate_box(k, polygon, centre);
            else if constexpr (std::is_same_v<K, TriangleFilter>) return integrate_triangle(k, polygon, centre);
            else if constexpr (std::is_same_v<K, GaussianFilter>) return integrate_gaussian(k, polygon, centre);
            else return integrate_blackman_harris(k, polygon, centre);
        },
        filter);
}

}  // namespace cryptomatte::render
