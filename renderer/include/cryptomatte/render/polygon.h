// Convex polygons in raster space, for the scanline method's exact visibility: a half-plane
// split that keeps both parts, shoelace area and centroid. Fixed capacity, so cutting a
// pixel into pieces does not allocate.
#pragma once

#include <array>
#include <cmath>

namespace cryptomatte::render {

struct Point2 {
    double x = 0.0;
    double y = 0.0;
};

// a·x + b·y + c; the inside is where it is >= 0. Normalised lines (a² + b² = 1) measure the
// signed distance in pixels, which is what the split's tolerance is in.
struct Line2 {
    double a = 0.0;
    double b = 0.0;
    double c = 0.0;

    double at(const Point2& p) const { return a * p.x + b * p.y + c; }
    // The line with the same zero set scaled to unit normal; (0, 0, c) stays as it is.
    Line2 normalised() const {
        const double n = std::hypot(a, b);
        return n > 0.0 ? Line2{a / n, b / n, c / n} : *this;
    }
};

// The line through a and then b, normalised, with the inside on its left: for a polygon of
// positive area, its edge from a to b.
inline Line2 edge_line(const Point2& a, const Point2& b) {
    const double nx = a.y - b.y, ny = b.x - a.x;
    return Line2{nx, ny, -(nx * a.x + ny * a.y)}.normalised();
}

// Vertices in the order that gives a positive shoelace area.
class ConvexPolygon {
public:
    // A pixel cut by a triangle's edges and a few depth lines has far fewer; a split that
    // would exceed it throws Error.
    static constexpr int kCapacity = 24;

    ConvexPolygon() = default;
    // The axis-aligned square [x0, x1] × [y0, y1].
    static ConvexPolygon rectangle(double x0, double y0, double x1, double y1);

    int size() const noexcept { return n_; }
    bool empty() const noexcept { return n_ < 3; }
    const Point2& operator[](int i) const { return v_[std::size_t(i)]; }
    void clear() noexcept { n_ = 0; }
    void push(const Point2& p);

    double area() const;
    Point2 centroid() const;
    // The bounding box.
    void bounds(double& x0, double& y0, double& x1, double& y1) const;

private:
    std::array<Point2, kCapacity> v_{};
    int n_ = 0;
};

// Vertices within this distance of a line count as on it, so that slivers of rounding size
// are not made.
inline constexpr double kSplitTolerance = 1e-12;

// How a polygon lies against a line: wholly inside, wholly outside, or across it.
enum class Side { Inside, Outside, Across };
Side side_of(const ConvexPolygon& polygon, const Line2& line);

// The parts of `polygon` inside and outside `line` (either may be empty). Both keep the
// orientation.
void split(const ConvexPolygon& polygon, const Line2& line, ConvexPolygon& inside, ConvexPolygon& outside);
// Only the part inside.
ConvexPolygon clip(const ConvexPolygon& polygon, const Line2& line);
// Clipped to the rectangle [x0, x1] × [y0, y1].
ConvexPolygon clip_to_rectangle(const ConvexPolygon& polygon, double x0, double y0, double x1, double y1);

}  // namespace cryptomatte::render
