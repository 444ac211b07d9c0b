// The scanline method against answers computed independently of it: exact areas by vertical
// slicing (the renderer clips by half-planes instead), the filters' integrals by nested
// one-dimensional quadrature (the renderer integrates along edges), the tessellation's outline
// by gift wrapping, and the ray caster converging to it as its samples grow.
#include "analytic_scene.h"

#include <cryptomatte/render/filter_integral.h>
#include <cryptomatte/render/render.h>
#include <cryptomatte/render/scene_json.h>
#include <cryptomatte/render/tessellate.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <numbers>
#include <random>

using namespace cryptomatte;
using namespace cryptomatte::render;
using namespace cryptomatte::render::analytic;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = fs::path(CRYPTOMATTE_SOURCE_DIR) / "samples/scenes";

struct P {
    double x, y;
};
using Poly = std::vector<P>;  // convex, either orientation

Poly square(double x, double y, double side = 1.0) { return {{x, y}, {x + side, y}, {x + side, y + side}, {x, y + side}}; }

// The lowest and highest y of a convex polygon at x; false where it has none.
bool chord(const Poly& poly, double x, double& lo, double& hi) {
    lo = std::numeric_limits<double>::infinity();
    hi = -lo;
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const P& a = poly[i];
        const P& b = poly[(i + 1) % poly.size()];
        if (x < std::min(a.x, b.x) || x > std::max(a.x, b.x)) continue;
        if (a.x == b.x) {
            lo = std::min({lo, a.y, b.y});
            hi = std::max({hi, a.y, b.y});
        } else {
            const double y = a.y + (x - a.x) / (b.x - a.x) * (b.y - a.y);
            lo = std::min(lo, y);
            hi = std::max(hi, y);
        }
    }
    return lo <= hi;
}

// Where the chord of an intersection of convex polygons can bend: at corners and where two
// edges cross.
std::vector<double> breakpoints(const std::vector<Poly>& polys) {
    std::vector<double> xs;
    std::vector<std::pair<P, P>> edges;
    for (const Poly& p : polys)
        for (std::size_t i = 0; i < p.size(); ++i) {
            xs.push_back(p[i].x);
            edges.emplace_back(p[i], p[(i + 1) % p.size()]);
        }
    for (std::size_t i = 0; i < edges.size(); ++i)
        for (std::size_t j = i + 1; j < edges.size(); ++j) {
            const auto [a, b] = edges[i];
            const auto [c, d] = edges[j];
            const double den = (b.x - a.x) * (d.y - c.y) - (b.y - a.y) * (d.x - c.x);
            if (den == 0.0) continue;
            const double t = ((c.x - a.x) * (d.y - c.y) - (c.y - a.y) * (d.x - c.x)) / den;
            const double u = ((c.x - a.x) * (b.y - a.y) - (c.y - a.y) * (b.x - a.x)) / den;
            if (t >= 0 && t <= 1 && u >= 0 && u <= 1) xs.push_back(a.x + t * (b.x - a.x));
        }
    std::sort(xs.begin(), xs.end());
    xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
    return xs;
}

// The chord of the intersection at x: [lo, hi], or false.
bool intersection_chord(const std::vector<Poly>& polys, double x, double& lo, double& hi) {
    lo = -std::numeric_limits<double>::infinity();
    hi = -lo;
    for (const Poly& p : polys) {
        double l, h;
        if (!chord(p, x, l, h)) return false;
        lo = std::max(lo, l);
        hi = std::min(hi, h);
    }
    return lo < hi;
}

// The exact area of an intersection of convex polygons, by vertical slices: between breakpoints
// the chord's length is linear in x, so its value at the midpoint gives the slice exactly.
double intersection_area(const std::vector<Poly>& polys) {
    const std::vector<double> xs = breakpoints(polys);
    double area = 0.0;
    for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
        double lo, hi;
        if (intersection_chord(polys, 0.5 * (xs[i] + xs[i + 1]), lo, hi)) area += (xs[i + 1] - xs[i]) * (hi - lo);
    }
    return area;
}

// The half of a big square where a·x + b·y + c >= 0.
Poly half_plane(double a, double b, double c) {
    const Poly big = {{-1000, -1000}, {1000, -1000}, {1000, 1000}, {-1000, 1000}};
    Poly out;
    for (std::size_t i = 0; i < big.size(); ++i) {
        const P& p = big[i];
        const P& q = big[(i + 1) % big.size()];
        const double dp = a * p.x + b * p.y + c, dq = a * q.x + b * q.y + c;
        if (dp >= 0) out.push_back(p);
        if ((dp >= 0) != (dq >= 0)) {
            const double t = dp / (dp - dq);
            out.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
        }
    }
    return out;
}

// A triangle whose corners project onto raster points, at `depth` (flat_scene's camera: a
// unit is a pixel at depth width / 2).
void add_triangle(Scene& s, const std::string& name, std::size_t material, const Poly& corners, double depth) {
    const double unit = depth / (0.5 * s.camera.width);
    auto mesh = std::make_shared<Mesh>();
    for (const P& c : corners)
        mesh->vertices.push_back({(c.x - 0.5 * s.camera.width) * unit, (0.5 * s.camera.height - c.y) * unit, -depth});
    mesh->triangles.push_back({0, 1, 2});
    mesh->build_bvh();
    Object o;
    o.name = name;
    o.material = material;
    o.shape = mesh;
    s.objects.push_back(o);
}

Poly rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

// The area of a convex mesh's projection through flat_scene's 32-pixel camera: the hull of
// its projected corners, by gift wrapping.
double outline_area(const Mesh& mesh, const Pose& pose) {
    const Affine to_world = object_to_world(pose);
    Poly projected;
    for (const Vec3& v : mesh.vertices) {
        const Vec3 p = to_world.point(v);
        projected.push_back({16.0 + 16.0 * p.x / -p.z, 16.0 - 16.0 * p.y / -p.z});
    }
    Poly hull;
    std::size_t start = 0;
    for (std::size_t i = 1; i < projected.size(); ++i)
        if (projected[i].x < projected[start].x) start = i;
    std::size_t at = start;
    do {
        hull.push_back(projected[at]);
        std::size_t next = (at + 1) % projected.size();
        for (std::size_t i = 0; i < projected.size(); ++i) {
            const P& a = projected[at];
            const double turn = (projected[next].x - a.x) * (projected[i].y - a.y) -
                                (projected[next].y - a.y) * (projected[i].x - a.x);
            if (turn < 0) next = i;
        }
        at = next;
    } while (at != start && hull.size() <= projected.size());
    double area = 0.0;
    for (std::size_t i = 0; i < hull.size(); ++i)
        area += hull[i].x * hull[(i + 1) % hull.size()].y - hull[(i + 1) % hull.size()].x * hull[i].y;
    return 0.5 * std::abs(area);
}

}  // namespace

TEST(Scanline, TriangleCoversEachPixelByItsExactArea) {
    Scene s = flat_scene(16, 16, 1, BoxFilter{1.0});
    const Poly triangle = {{1.3, 2.7}, {14.2, 5.1}, {6.6, 15.4}};
    add_triangle(s, "triangle", add_material(s, "m", 1.0), triangle, 8.0);
    const RenderResult r = render_full(s);
    EXPECT_EQ(r.stats.method, RenderMethod::Scanline);
    EXPECT_EQ(r.stats.instants, 1u);
    double worst = 0.0, total = 0.0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            const double exact = intersection_area({triangle, square(x, y)});
            worst = std::max(worst, std::abs(coverage(r, "triangle", x, y) - exact));
            worst = std::max(worst, std::abs(coverage(r, "", x, y) - (1.0 - exact)));
            total += coverage(r, "triangle", x, y);
        }
    EXPECT_LT(worst, 1e-6);
    // The triangle's area by the shoelace formula: 0.5 |(b − a) × (c − a)|.
    EXPECT_NEAR(total, 0.5 * std::abs(12.9 * 12.7 - 2.4 * 5.3), 1e-6);
    std::cout << fmt::format("triangle over 16x16: largest error {:.2g}\n", worst);
}

TEST(Scanline, OverlappingOpaquePolygonsPartitionEachPixelInBothDepthOrders) {
    const Poly triangle = {{2.25, 1.5}, {13.6, 6.35}, {4.1, 14.8}};
    const Poly quad = rect(5.5, 3.25, 15.1, 11.7);
    for (const bool triangle_in_front : {true, false}) {
        SCOPED_TRACE(triangle_in_front ? "triangle in front" : "quad in front");
        Scene s = flat_scene(16, 16, 1, BoxFilter{1.0});
        const std::size_t m = add_material(s, "m", 1.0);
        add_triangle(s, "triangle", m, triangle, triangle_in_front ? 6.0 : 11.0);
        add_rect(s, "quad", m, quad[0].x, quad[0].y, quad[2].x, quad[2].y, triangle_in_front ? 11.0 : 6.0);
        const RenderResult r = render_full(s);
        double worst = 0.0;
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x) {
                const double t = intersection_area({triangle, square(x, y)});
                const double q = intersection_area({quad, square(x, y)});
                const double both = intersection_area({triangle, quad, square(x, y)});
                const double want_t = triangle_in_front ? t : t - both;
                const double want_q = triangle_in_front ? q - both : q;
                worst = std::max({worst, std::abs(coverage(r, "triangle", x, y) - want_t),
                                  std::abs(coverage(r, "quad", x, y) - want_q),
                                  std::abs(coverage(r, "", x, y) - (1.0 - t - q + both))});
            }
        EXPECT_LT(worst, 1e-6);
    }
}

TEST(Scanline, InterpenetratingQuadsSplitAtTheirIntersectionLine) {
    // Two opaque quads through one line at depth 8, turned ±25° about their vertical axis and
    // then 30° about the view axis: an X in depth whose crossing is a slanted line in the image.
    Scene s = flat_scene(16, 16, 1, BoxFilter{1.0});
    const std::size_t m = add_material(s, "m", 1.0);
    const Vec3 through{0.37, -0.21, -8.0};
    for (const auto& [name, turn] : {std::pair{"a", 25.0}, std::pair{"b", -25.0}}) {
        Object o;
        o.name = name;
        o.material = m;
        o.shape = Quad{30.0, 30.0};
        const Pose pose{through, {0.0, turn, 30.0}, {1, 1, 1}};
        o.motion = Motion{pose, pose};
        s.objects.push_back(o);
    }
    // 1/depth on each quad's plane, at raster (x, y): the ray's direction d over n·d / n·p.
    const auto inverse_depth = [&](double turn, double x, double y) {
        const Affine to_world = object_to_world(Pose{through, {0.0, turn, 30.0}, {1, 1, 1}});
        const Vec3 n = to_world.vector({0, 0, 1});
        const Vec3 d{(x - 8.0) / 8.0, (8.0 - y) / 8.0, -1.0};
        return dot(n, d) / dot(n, through);
    };
    // The affine difference wa − wb from three points, and the half of the image where a is in front.
    const double w0 = inverse_depth(25, 0, 0) - inverse_depth(-25, 0, 0);
    const double wx = inverse_depth(25, 1, 0) - inverse_depth(-25, 1, 0) - w0;
    const double wy = inverse_depth(25, 0, 1) - inverse_depth(-25, 0, 1) - w0;
    const Poly a_in_front = half_plane(wx, wy, w0);
    const RenderResult r = render_full(s);
    double worst = 0.0;
    int split = 0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            const double a = intersection_area({a_in_front, square(x, y)});
            if (a > 1e-3 && a < 1 - 1e-3) ++split;
            worst = std::max({worst, std::abs(coverage(r, "a", x, y) - a), std::abs(coverage(r, "b", x, y) - (1 - a))});
        }
    EXPECT_GT(split, 10);  // the line crosses the image
    EXPECT_LT(worst, 1e-6);
}

namespace {

// A sphere over a wall, with a half-transparent quad in front of the left half of the image
// (`glass`) and a quad cutting through the sphere's front (`blade`), over the right half.
RenderResult sphere_over_wall(bool glass, bool blade) {
    Scene s = flat_scene(32, 32, 1, BoxFilter{1.0});
    add_rect(s, "wall", add_material(s, "wall", 1.0), -5, -5, 40, 40, 40.0);
    Object ball;
    ball.name = "ball";
    ball.material = add_material(s, "m", 1.0);
    ball.shape = Sphere{7.0};
    const Pose pose{{0.3, 0.2, -20.0}, {}, {1, 1, 1}};
    ball.motion = Motion{pose, pose};
    s.objects.push_back(ball);
    if (glass) add_rect(s, "glass", add_material(s, "glass", 0.5), 0, 0, 16, 32, 4.0);
    if (blade) add_rect(s, "blade", add_material(s, "blade", 1.0), 16, 0, 32, 32, 16.0);
    return render_full(s);
}

std::size_t pixels_of(const RenderResult& r, const std::string& name) {
    std::size_t n = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) n += coverage(r, name, x, y) > 0.0;
    return n;
}

void expect_every_pixel_whole(const RenderResult& r) {
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            double sum = 0.0;
            for (const IdCoverage& c : r.full_coverage[0][r.beauty.index(x, y)]) sum += c.coverage;
            EXPECT_NEAR(sum, 1.0, 1e-9) << x << "," << y;
        }
}

}  // namespace

TEST(Scanline, AnOpaqueSphereApartInDepthTakesTheOutlinePathBehindGlassTooAndDeclinesWhereCut) {
    // Alone in front of a wall, and behind glass: every pixel of the sphere but its rim's
    // densest is settled by its outline, and the glass takes exactly half of what the sphere
    // shows without it.
    const RenderResult bare = sphere_over_wall(false, false);
    const RenderResult behind = sphere_over_wall(true, false);
    const std::size_t sphere_pixels = pixels_of(bare, "ball");
    ASSERT_GT(sphere_pixels, 100u);
    EXPECT_GE(bare.stats.outline_pixels, sphere_pixels * 9 / 10);
    EXPECT_GE(behind.stats.outline_pixels, sphere_pixels * 9 / 10);
    double worst = 0.0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            const double expected = (x < 16 ? 0.5 : 1.0) * coverage(bare, "ball", x, y);
            worst = std::max(worst, std::abs(coverage(behind, "ball", x, y) - expected));
        }
    EXPECT_LT(worst, 1e-12);
    expect_every_pixel_whole(bare);
    expect_every_pixel_whole(behind);

    // A quad 4 in front of the sphere's centre cuts its front where the sphere meets the quad's
    // plane: in pixels that circle crosses, the quad's depth lies within the sphere's, and the
    // polygons take the pixel. In front of the quad the sphere shows within that circle, radius
    // √(7² − 4²) at depth 16, one pixel per unit there, centred at (16.3, 15.8).
    const RenderResult cut = sphere_over_wall(false, true);
    EXPECT_LT(cut.stats.outline_pixels, sphere_pixels - 10);
    EXPECT_GT(cut.stats.outline_pixels, sphere_pixels / 2);
    double right = 0.0;
    for (int y = 0; y < 32; ++y)
        for (int x = 16; x < 32; ++x) right += coverage(cut, "ball", x, y);
    const double radius = std::sqrt(33.0), d = 0.3;  // the circle's centre is d right of x = 16
    const double left_segment = radius * radius * std::acos(d / radius) - d * std::sqrt(radius * radius - d * d);
    EXPECT_NEAR(right, std::numbers::pi * radius * radius - left_segment, 0.5);  // the tessellation's error
    expect_every_pixel_whole(cut);
    std::cout << fmt::format("sphere of {} pixels: {} by its outline alone, {} behind glass, {} cut by a quad\n",
                             sphere_pixels, bare.stats.outline_pixels, behind.stats.outline_pixels,
                             cut.stats.outline_pixels);
}

TEST(Scanline, AFineSmallSphereFallsBackToItsPolygonsWhereItsOutlineIsDense) {
    // 2.5 pixels across at a chordal error of 2e-4: hundreds of outline edges, dozens in a rim
    // pixel, more than a piece of a pixel may have corners. The rim takes the polygons' path.
    Scene s = flat_scene(32, 32, 1, BoxFilter{1.0});
    s.render.chordal_error = 2e-4;
    Object ball;
    ball.name = "ball";
    ball.material = add_material(s, "m", 1.0);
    ball.shape = Sphere{2.5};
    const Pose pose{{0.37, -0.21, -16.0}, {}, {1, 1, 1}};
    ball.motion = Motion{pose, pose};
    s.objects.push_back(ball);
    const RenderResult r = render_full(s);
    const Scene polygons = tessellated(s);
    const Mesh& mesh = *std::get<std::shared_ptr<const Mesh>>(polygons.objects[0].shape);
    EXPECT_GT(mesh.quads.size(), 5000u);
    EXPECT_NEAR(total_coverage(r, "ball"), outline_area(mesh, pose), 1e-6);
    std::size_t sphere_pixels = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) sphere_pixels += coverage(r, "ball", x, y) > 0.0;
    EXPECT_LT(r.stats.outline_pixels, sphere_pixels);  // the rim declined
}

TEST(Scanline, AGroundReachingBehindTheCameraIsCutAtTheLensWhateverTheTiles) {
    // A 1 km ground 1.7 m below a level camera: its corners behind the lens are cut at the near
    // plane and project far outside the image. Below the horizon it covers every pixel.
    std::vector<std::vector<IdCoverage>> first;
    for (const int tile : {1, 5, 32}) {
        SCOPED_TRACE(tile);
        Scene s = flat_scene(16, 16, 1, GaussianFilter{2.0});
        s.render.tile_size = tile;
        Object ground;
        ground.name = "ground";
        ground.material = add_material(s, "m", 1.0);
        ground.shape = Quad{1000.0, 1000.0};
        const Pose pose{{3.0, -1.7, 0.0}, {-90, 0, 0}, {1, 1, 1}};
        ground.motion = Motion{pose, pose};
        s.objects.push_back(ground);
        const RenderResult r = render_full(s);
        for (int y = 10; y < 16; ++y)
            for (int x = 0; x < 16; ++x) EXPECT_NEAR(coverage(r, "ground", x, y), 1.0, 1e-12) << x << "," << y;
        for (int y = 0; y < 6; ++y)
            for (int x = 0; x < 16; ++x) EXPECT_EQ(coverage(r, "ground", x, y), 0.0) << x << "," << y;
        if (first.empty()) {
            first = r.full_coverage[0];
        } else {
            ASSERT_EQ(first.size(), r.full_coverage[0].size());
            for (std::size_t p = 0; p < first.size(); ++p) {
                ASSERT_EQ(first[p].size(), r.full_coverage[0][p].size()) << p;
                for (std::size_t k = 0; k < first[p].size(); ++k) {
                    EXPECT_EQ(first[p][k].id, r.full_coverage[0][p][k].id);
                    EXPECT_EQ(first[p][k].coverage, r.full_coverage[0][p][k].coverage) << p;
                }
            }
        }
    }
}

TEST(Scanline, HalfTransparentQuadOverAnOpaqueOneAndTheBackground) {
    Scene s = flat_scene(16, 16, 1, BoxFilter{1.0});
    const Poly opaque = rect(1.5, 2.25, 10.3, 13.6);
    const Poly glass = rect(5.6, 0.4, 15.2, 9.7);
    add_rect(s, "opaque", add_material(s, "solid", 1.0), 1.5, 2.25, 10.3, 13.6, 10.0);
    add_rect(s, "glass", add_material(s, "glass", 0.5), 5.6, 0.4, 15.2, 9.7, 5.0);
    const RenderResult r = render_full(s);
    double worst = 0.0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            const double o = intersection_area({opaque, square(x, y)});
            const double g = intersection_area({glass, square(x, y)});
            const double both = intersection_area({opaque, glass, square(x, y)});
            // Glass takes half of what it covers; the solid loses half under the glass; the
            // background keeps what nothing covers and half of the glass over nothing.
            const double background = (1 - o - g + both) + 0.5 * (g - both);
            worst = std::max({worst, std::abs(coverage(r, "glass", x, y) - 0.5 * g),
                              std::abs(coverage(r, "opaque", x, y) - (o - 0.5 * both)),
                              std::abs(coverage(r, "", x, y) - background),
                              std::abs(double(r.beauty.plane(3)[r.beauty.index(x, y)]) - (1 - background))});
        }
    EXPECT_LT(worst, 1e-6);
}

TEST(Scanline, TessellatedSphereCoversItsProjectedPolygonWithinTheChordalError) {
    // A sphere of 6.3 pixels at depth 16 (a unit is a pixel there), off the pixel grid.
    Scene s = flat_scene(32, 32, 1, BoxFilter{1.0});
    Object ball;
    ball.name = "ball";
    ball.material = add_material(s, "m", 1.0);
    ball.shape = Sphere{6.3};
    const Pose pose{{0.43, -0.27, -16.0}, {10, 20, 0}, {1, 1, 1}};
    ball.motion = Motion{pose, pose};
    s.objects.push_back(ball);
    const RenderResult r = render_full(s);

    // The tessellation the render used, projected; its outline by gift wrapping.
    const Scene polygons = tessellated(s);
    const Mesh& mesh = *std::get<std::shared_ptr<const Mesh>>(polygons.objects[0].shape);
    const double outline = outline_area(mesh, pose);
    EXPECT_NEAR(total_coverage(r, "ball"), outline, 1e-6);
    // And the polygon is close to the sphere's own outline, near the axis a disc of radius
    // 16 · tan(asin(6.3 / distance)) pixels.
    const double seen = 16.0 * std::tan(std::asin(6.3 / length(pose.translate)));
    EXPECT_NEAR(outline, std::numbers::pi * seen * seen, 0.005 * std::numbers::pi * seen * seen);

    // The chordal error: how far inside the sphere the triangles reach, sampled densely, in
    // pixels at the nearest distance (a unit is 16 / (16 − 6.3) pixels there at most).
    const double radius_pixels = radius_in_pixels(s, s.objects[0], 6.3);
    double deepest = 0.0;
    for (const auto& tri : mesh.triangles)
        for (int i = 0; i <= 8; ++i)
            for (int j = 0; i + j <= 8; ++j) {
                const Vec3 p = mesh.vertices[tri[0]] * (1 - (i + j) / 8.0) + mesh.vertices[tri[1]] * (i / 8.0) +
                               mesh.vertices[tri[2]] * (j / 8.0);
                deepest = std::max(deepest, 6.3 - length(p));
            }
    const double error_pixels = deepest / 6.3 * radius_pixels;
    EXPECT_LE(error_pixels, s.render.chordal_error);
    EXPECT_LE(error_pixels, r.stats.chordal_error);
    EXPECT_LE(r.stats.chordal_error, s.render.chordal_error);
    EXPECT_GT(error_pixels, 0.3 * s.render.chordal_error);  // not finer than it needs to be
    std::cout << fmt::format("sphere of {:.2f} px: {} triangles, chordal error {:.4f} px (bound {:.4f})\n",
                             radius_pixels, mesh.triangles.size(), error_pixels, r.stats.chordal_error);

    // A disc's polygon: corners on the circle, so its error is r (1 − cos(π / n)); past the
    // segment cap the error grows, and the stats say how far.
    for (const double pixels : {0.5, 3.0, 40.0, 2000.0}) {
        const int n = disc_segments(pixels, 0.05);
        EXPECT_LE(pixels * disc_chordal_error(n), 0.05 + 1e-12) << pixels;
    }
    EXPECT_EQ(disc_segments(1e5, 0.05), kMaxSegments);
    EXPECT_GT(1e5 * disc_chordal_error(kMaxSegments), 0.05);
}

namespace {

// A filter's integral over a convex polygon by nested quadrature: the inner integral over y
// in closed form (the kernel's antiderivative), the outer over x by 16-point Gauss–Legendre on
// 32 pieces between every x where the integrand can bend.
double reference_integral(const Filter& f, const Poly& poly, P c) {
    const double r = filter_radius(f);
    std::vector<double> xs = breakpoints({poly});
    for (double x : {c.x - r, c.x, c.x + r}) xs.push_back(x);
    // Where an edge crosses the kernel's kinks in y.
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const P& a = poly[i];
        const P& b = poly[(i + 1) % poly.size()];
        for (double y : {c.y - r, c.y, c.y + r})
            if ((a.y - y) * (b.y - y) < 0) xs.push_back(a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x));
    }
    std::sort(xs.begin(), xs.end());
    double lo_x = std::numeric_limits<double>::infinity(), hi_x = -lo_x;
    for (const P& p : poly) {
        lo_x = std::min(lo_x, p.x);
        hi_x = std::max(hi_x, p.x);
    }
    // The inner integral ∫ k(u, v) dv over [v0, v1].
    const auto inner = [&](double u, double v0, double v1) -> double {
        if (const auto* box = std::get_if<BoxFilter>(&f)) {
            const double h = 0.5 * box->width;
            if (std::abs(u) >= h) return 0.0;
            return std::max(0.0, std::min(v1, h) - std::max(v0, -h));
        }
        if (const auto* tent = std::get_if<TriangleFilter>(&f)) {
            const double h = tent->radius();
            if (std::abs(u) >= h) return 0.0;
            const auto T = [&](double v) {  // ∫₀^v (1 − |t|/h) dt, clamped to the support
                v = std::clamp(v, -h, h);
                return v - std::copysign(v * v / (2 * h), v);
            };
            return (1 - std::abs(u) / h) * (T(v1) - T(v0));
        }
        if (const auto* g = std::get_if<GaussianFilter>(&f)) {
            const double R = g->radius();
            if (std::abs(u) >= R) return 0.0;
            const double h = std::sqrt(R * R - u * u);
            const double a = std::max(v0, -h), b = std::min(v1, h);
            if (a >= b) return 0.0;
            const double s = std::sqrt(2.0) / R;  // ∫ exp(−2v²/R²) dv = (√π / 2s) erf(s v)
            return std::exp(-2 * u * u / (R * R)) * std::sqrt(std::numbers::pi) / (2 * s) *
                   (std::erf(s * b) - std::erf(s * a));
        }
        const auto& bh = std::get<BlackmanHarrisFilter>(f);
        const double W = bh.radius();
        if (std::abs(u) >= W) return 0.0;
        const double k = std::numbers::pi / W;
        const auto K = [&](double v) {
            v = std::clamp(v, -W, W);
            return 0.35875 * v + 0.48829 * std::sin(k * v) / k + 0.14128 * std::sin(2 * k * v) / (2 * k) +
                   0.01168 * std::sin(3 * k * v) / (3 * k);
        };
        return bh.evaluate(u, 0.0) / bh.evaluate(0.0, 0.0) * (K(v1) - K(v0));
    };
    static const double nodes[16] = {-0.9894009349916499, -0.9445750230732326, -0.8656312023878318,
                                     -0.7554044083550030, -0.6178762444026438, -0.4580167776572274,
                                     -0.2816035507792589, -0.0950125098376374, 0.0950125098376374,
                                     0.2816035507792589,  0.4580167776572274,  0.6178762444026438,
                                     0.7554044083550030,  0.8656312023878318,  0.9445750230732326,
                                     0.9894009349916499};
    static const double weights[16] = {0.0271524594117541, 0.0622535239386479, 0.0951585116824928,
                                       0.1246289712555339, 0.1495959888165767, 0.1691565193950025,
                                       0.1826034150449236, 0.1894506104550685, 0.1894506104550685,
                                       0.1826034150449236, 0.1691565193950025, 0.1495959888165767,
                                       0.1246289712555339, 0.0951585116824928, 0.0622535239386479,
                                       0.0271524594117541};
    double sum = 0.0;
    for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
        const double a = std::max(xs[i], lo_x), b = std::min(xs[i + 1], hi_x);
        if (a >= b) continue;
        for (int piece = 0; piece < 32; ++piece) {
            const double p0 = a + (b - a) * piece / 32, p1 = a + (b - a) * (piece + 1) / 32;
            for (int q = 0; q < 16; ++q) {
                const double x = 0.5 * (p0 + p1) + 0.5 * (p1 - p0) * nodes[q];
                double lo, hi;
                if (!chord(poly, x, lo, hi)) continue;
                sum += 0.5 * (p1 - p0) * weights[q] * inner(x - c.x, lo - c.y, hi - c.y);
            }
        }
    }
    return sum;
}

}  // namespace

TEST(FilterIntegral, BoxAndTentExactGaussianAndBlackmanHarrisWithinTheirBound) {
    // Random triangles and quadrilaterals inside one pixel (faces are pieces of pixels), against
    // every pixel centre the filter reaches.
    std::mt19937_64 random(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const std::vector<std::pair<Filter, double>> filters = {
        {BoxFilter{1.0}, 1e-12},         {BoxFilter{2.3}, 1e-12},           {TriangleFilter{2.0}, 1e-12},
        {TriangleFilter{3.1}, 1e-12},    {GaussianFilter{2.0}, 1e-5},       {GaussianFilter{1.0}, 1e-5},
        {GaussianFilter{3.3}, 1e-5},     {BlackmanHarrisFilter{1.5}, 1e-5}, {BlackmanHarrisFilter{2.2}, 1e-5}};
    for (const auto& [filter, bound] : filters) {
        SCOPED_TRACE(describe(filter));
        const int reach = int(std::floor(filter_radius(filter) + 0.5));
        double worst = 0.0;
        for (int trial = 0; trial < 60; ++trial) {
            Poly poly;
            for (int k = 0; k < 3 + trial % 2; ++k) poly.push_back({unit(random), unit(random)});
            if (poly.size() == 4) poly = {{0.1, 0.05}, {0.93, 0.2}, {0.8, 0.97}, {0.02, 0.7}};
            ConvexPolygon face;
            const double twice = (poly[1].x - poly[0].x) * (poly[2].y - poly[0].y) -
                                 (poly[1].y - poly[0].y) * (poly[2].x - poly[0].x);
            if (twice < 0) std::reverse(poly.begin(), poly.end());
            for (const P& p : poly) face.push({p.x, p.y});
            for (int dy = -reach; dy <= reach; ++dy)
                for (int dx = -reach; dx <= reach; ++dx) {
                    const P c{dx + 0.5, dy + 0.5};
                    const double got = integrate_filter(filter, face, {c.x, c.y});
                    const double want = reference_integral(filter, poly, c);
                    worst = std::max(worst, std::abs(got - want) / filter_integral(filter));
                }
        }
        EXPECT_LT(worst, bound);
        std::cout << fmt::format("{}: largest error {:.2g} of the pixel's weight\n", describe(filter), worst);
    }
}

TEST(Scanline, EveryFilterSumsToOneOverAPixelAndMatchesTheClosedForm) {
    // A pixel wholly covered: each filter's weights over the pixels it reaches sum to its integral,
    // so one object's coverage is 1 to rounding in every pixel.
    for (const Filter& f : {Filter{BoxFilter{1.0}}, Filter{TriangleFilter{2.0}}, Filter{GaussianFilter{2.0}},
                            Filter{BlackmanHarrisFilter{1.5}}}) {
        SCOPED_TRACE(describe(f));
        Scene s = flat_scene(8, 8, 1, f);
        add_rect(s, "wall", add_material(s, "m", 1.0), -10, -10, 20, 20, 4.0);
        const RenderResult r = render_full(s);
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) EXPECT_NEAR(coverage(r, "wall", x, y), 1.0, 1e-12);
    }
}

TEST(Scanline, StatsSayWhatIsExactAndWhatIsSampled) {
    Scene still = load_scene(kScenes / "assets.json");
    still.camera.width = 32;
    still.camera.height = 18;
    const RenderResult a = render::render(still);
    EXPECT_EQ(a.stats.instants, 1u);
    EXPECT_EQ(describe_samples(a.stats), "exact");
    EXPECT_NE(format_stats(a.stats).find("scanline, exact coverage"), std::string::npos);

    Scene moving = load_scene(kScenes / "motion.json");
    moving.camera.width = 32;
    moving.camera.height = 18;
    moving.render.samples = 3;
    const RenderResult m = render::render(moving);
    EXPECT_EQ(m.stats.instants, 9u);
    EXPECT_EQ(describe_samples(m.stats), "exact in space, 3x3 in time and lens");
    EXPECT_NE(format_stats(m.stats).find("scanline, exact in space, 9 time and lens samples (3x3)"),
              std::string::npos);

    still.render.method = RenderMethod::Raycast;
    const RenderResult c = render::render(still);
    EXPECT_EQ(describe_samples(c.stats), "4x4");
    EXPECT_GT(c.stats.camera_rays, 0u);
    EXPECT_NE(format_stats(c.stats).find("ray cast, 4x4 samples per pixel"), std::string::npos);
}

namespace {

struct Errors {
    double mean = 0.0;
    double max = 0.0;
    std::size_t where = 0;  // pixel index of the largest
};

// Every ID's coverage in every pixel, ray cast against scanline.
Errors compare(const RenderResult& sampled, const RenderResult& exact) {
    Errors e;
    std::size_t count = 0;
    for (std::size_t k = 0; k < exact.full_coverage.size(); ++k)
        for (std::size_t p = 0; p < exact.full_coverage[k].size(); ++p) {
            std::map<Id, double> diff;
            for (const IdCoverage& c : exact.full_coverage[k][p]) diff[c.id] += c.coverage;
            for (const IdCoverage& c : sampled.full_coverage[k][p]) diff[c.id] -= c.coverage;
            for (const auto& [id, d] : diff) {
                e.mean += std::abs(d);
                if (std::abs(d) > e.max) e.where = p;
                e.max = std::max(e.max, std::abs(d));
                ++count;
            }
        }
    e.mean /= double(std::max<std::size_t>(count, 1));
    return e;
}

}  // namespace

TEST(Convergence, TheRayCasterApproachesTheScanlineCoverage) {
    // On the static scenes (stress with its birds held still), the ray caster renders the very
    // polygons the scanline method renders, at n × n = 4 to 256 samples.
    std::cout << "scene | n | mean abs error | max abs error\n";
    for (const char* name : {"assets.json", "grass.json", "stress.json"}) {
        SCOPED_TRACE(name);
        Scene s = load_scene(kScenes / name);
        s.camera.width = 64;
        s.camera.height = 36;
        s.render.types = {{"CryptoObject", NameRule::Object}};
        for (Object& o : s.objects) o.motion.close = o.motion.open;
        RenderOptions full;
        full.keep_full_coverage = true;
        const RenderResult exact = render::render(s, full);
        Scene polygons = tessellated(s);
        polygons.render.method = RenderMethod::Raycast;
        std::vector<Errors> errors;
        for (const int n : {2, 4, 8, 16}) {
            polygons.render.samples = n;
            errors.push_back(compare(render::render(polygons, full), exact));
            std::cout << fmt::format("{} | {} | {:.3g} | {:.3g} (pixel {},{})\n", name, n, errors.back().mean, errors.back().max, errors.back().where % 64, errors.back().where / 64);
        }
        for (std::size_t i = 1; i < errors.size(); ++i) EXPECT_LT(errors[i].mean, errors[i - 1].mean);
        EXPECT_LT(errors.back().max, errors.front().max);
        // The rate: mean error ∝ n^−rate, fitted from n = 2 to 16.
        const double rate = std::log(errors.front().mean / errors.back().mean) / std::log(8.0);
        std::cout << fmt::format("{}: mean error falls as n^-{:.2f}\n", name, rate);
        EXPECT_GT(rate, 1.0);  // stratified sampling of edges: faster than 1/n
    }
}
