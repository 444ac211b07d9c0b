#include <cryptomatte/error.h>
#include <cryptomatte/render/polygon.h>

#include <algorithm>
#include <limits>

namespace cryptomatte::render {

ConvexPolygon ConvexPolygon::rectangle(double x0, double y0, double x1, double y1) {
    ConvexPolygon p;
    p.push({x0, y0});
    p.push({x1, y0});
    p.push({x1, y1});
    p.push({x0, y1});
    return p;
}

void ConvexPolygon::push(const Point2& p) {
    if (n_ == kCapacity)
        throw Error({}, "scanline", "a pixel was cut into a piece of more than 24 corners");
    v_[std::size_t(n_++)] = p;
}

double ConvexPolygon::area() const {
    if (n_ < 3) return 0.0;
    // About the first vertex, so that far-off raster coordinates do not cost precision.
    double twice = 0.0;
    const Point2 o = v_[0];
    for (int i = 1; i + 1 < n_; ++i) {
        const double ax = v_[std::size_t(i)].x - o.x, ay = v_[std::size_t(i)].y - o.y;
        const double bx = v_[std::size_t(i + 1)].x - o.x, by = v_[std::size_t(i + 1)].y - o.y;
        twice += ax * by - ay * bx;
    }
    return 0.5 * twice;
}

Point2 ConvexPolygon::centroid() const {
    const Point2 o = v_[0];
    double twice = 0.0, cx = 0.0, cy = 0.0;
    for (int i = 1; i + 1 < n_; ++i) {
        const double ax = v_[std::size_t(i)].x - o.x, ay = v_[std::size_t(i)].y - o.y;
        const double bx = v_[std::size_t(i + 1)].x - o.x, by = v_[std::size_t(i + 1)].y - o.y;
        const double a = ax * by - ay * bx;
        twice += a;
        cx += a * (ax + bx);
        cy += a * (ay + by);
    }
    if (twice == 0.0) {  // degenerate: the vertices' mean
        Point2 m;
        for (int i = 0; i < n_; ++i) {
            m.x += v_[std::size_t(i)].x / n_;
            m.y += v_[std::size_t(i)].y / n_;
        }
        return m;
    }
    return {o.x + cx / (3.0 * twice), o.y + cy / (3.0 * twice)};
}

void ConvexPolygon::bounds(double& x0, double& y0, double& x1, double& y1) const {
    x0 = y0 = std::numeric_limits<double>::infinity();
    x1 = y1 = -x0;
    for (int i = 0; i < n_; ++i) {
        x0 = std::min(x0, v_[std::size_t(i)].x);
        x1 = std::max(x1, v_[std::size_t(i)].x);
        y0 = std::min(y0, v_[std::size_t(i)].y);
        y1 = std::max(y1, v_[std::size_t(i)].y);
    }
}

Side side_of(const ConvexPolygon& polygon, const Line2& line) {
    bool in = false, out = false;
    for (int i = 0; i < polygon.size(); ++i) {
        const double d = line.at(polygon[i]);
        in |= d > kSplitTolerance;
        out |= d < -kSplitTolerance;
    }
    if (out && in) return Side::Across;
    return out ? Side::Outside : Side::Inside;
}

void split(const ConvexPolygon& polygon, const Line2& line, ConvexPolygon& inside, ConvexPolygon& outside) {
    inside.clear();
    outside.clear();
    const int n = polygon.size();
    if (n < 3) return;
    double d[ConvexPolygon::kCapacity];
    bool any_in = false, any_out = false;
    for (int i = 0; i < n; ++i) {
        d[i] = line.at(polygon[i]);
        if (std::abs(d[i]) <= kSplitTolerance) d[i] = 0.0;
        any_in |= d[i] > 0.0;
        any_out |= d[i] < 0.0;
    }
    if (!any_out) {
        inside = polygon;
        return;
    }
    if (!any_in) {
        outside = polygon;
        return;
    }
    for (int i = 0; i < n; ++i) {
        const int j = i + 1 == n ? 0 : i + 1;
        const Point2& p = polygon[i];
        if (d[i] >= 0.0) inside.push(p);
        if (d[i] <= 0.0) outside.push(p);
        if ((d[i] > 0.0 && d[j] < 0.0) || (d[i] < 0.0 && d[j] > 0.0)) {
            const Point2& q = polygon[j];
            const double t = d[i] / (d[i] - d[j]);
            const Point2 cut{p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)};
            inside.push(cut);
            outside.push(cut);
        }
    }
    if (inside.size() < 3) inside.clear();
    if (outside.size() < 3) outside.clear();
}

ConvexPolygon clip(const ConvexPolygon& polygon, const Line2& line) {
    ConvexPolygon in, out;
    split(polygon, line, in, out);
    return in;
}

ConvexPolygon clip_to_rectangle(const ConvexPolygon& polygon, double x0, double y0, double x1, double y1) {
    double bx0, by0, bx1, by1;
    polygon.bounds(bx0, by0, bx1, by1);
    if (bx0 >= x0 && by0 >= y0 && bx1 <= x1 && by1 <= y1) return polygon;
    ConvexPolygon p = polygon;
    if (bx0 < x0) p = clip(p, {1.0, 0.0, -x0});
    if (bx1 > x1) p = clip(p, {-1.0, 0.0, x1});
    if (by0 < y0) p = clip(p, {0.0, 1.0, -y0});
    if (by1 > y1) p = clip(p, {0.0, -1.0, y1});
    return p;
}

}  // namespace cryptomatte::render
