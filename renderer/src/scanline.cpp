// The scanline method: exact visible areas, in the manner of Catmull's 1978 hidden-surface
// algorithm with anti-aliasing (docs/renderer.md explains it and its limits).
//
// For each instant (one, or n² time and lens samples with motion blur or depth of field) every
// polygon is projected: planar polygons stay planar, and 1/depth is affine over each. Per tile,
// rows of pixels are swept with an active list of the polygons (y-sorted) that cross the row,
// and each pixel square is cut into convex faces:
//   - polygons are added nearest first (by depth at the pixel's centre); each face a polygon
//     covers is split into the part inside it and the parts outside, so every face knows which
//     polygons cover it. A face already hidden by an opaque polygon in front of it everywhere
//     is not cut by the polygons behind;
//   - a face whose covering polygons change depth order inside it (they interpenetrate) is split
//     at their intersection line, where 1/depth is equal;
//   - in each face the order is then fixed: front to back, a polygon of opacity α over a region
//     of transmittance T gets α·T of the face and leaves T·(1 − α); the background gets what is
//     left, as the ray caster's samples do.
// Each face's share is weighed by the filter's integral over it (filter_integral.h) for every
// pixel it reaches, into the same sums the ray caster fills.
#include <cryptomatte/error.h>
#include <cryptomatte/parallel.h>
#include <cryptomatte/render/filter_integral.h>
#include <cryptomatte/render/polygon.h>
#include <cryptomatte/render/sampler.h>

#include "render_job.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace cryptomatte::render::detail {

namespace {

// Geometry nearer the lens than this, in metres, is cut off (the ray caster takes any t > 0):
// nearer, projected corners would lie so far out that edges lose precision in the image.
constexpr double kNear = 1e-3;

// A raster coordinate as a pixel index, held within [lo, hi] first: corners of polygons
// near the lens lie far outside any int.
int pixel_floor(double x, int lo, int hi) { return int(std::floor(std::clamp(x, double(lo), double(hi)))); }
int pixel_ceil(double x, int lo, int hi) { return int(std::ceil(std::clamp(x, double(lo), double(hi)))); }

// The outline of an opaque convex mesh (a tessellated sphere) at one instant: the convex hull
// of its projected corners, which is exactly the union of its front triangles, and the range of
// 1/depth over them. A pixel inside it and in front of everything else is wholly the mesh's.
struct ScreenHull {
    const Line2* edges = nullptr;    // normalised, the inside on the left
    const Point2* corners = nullptr;  // edge i runs from corner i to corner i + 1
    int count = 0;
    Point2 centre;       // of the corners
    double inner = 0.0;  // the distance from the centre to the nearest edge: a disc inside the hull

    bool contains_square(double x0, double y0, double x1, double y1) const {
        // Most pixels inside lie in the inner disc, which needs no edge.
        const double dx = std::max(std::abs(x0 - centre.x), std::abs(x1 - centre.x));
        const double dy = std::max(std::abs(y0 - centre.y), std::abs(y1 - centre.y));
        if (dx * dx + dy * dy <= inner * inner) return true;
        for (int i = 0; i < count; ++i) {
            const Line2& e = edges[i];
            if (e.at({x0, y0}) < 0.0 || e.at({x1, y0}) < 0.0 || e.at({x0, y1}) < 0.0 || e.at({x1, y1}) < 0.0)
                return false;
        }
        return true;
    }
};

// One polygon of the scene at one instant, in raster space. Stress scenes hold hundreds of
// thousands at once, and fresh memory is dear to fault in, so it is kept small: edges are
// made from the corners when asked for.
struct ScreenPolygon {
    const Point2* vertices = nullptr;  // convex, positive area
    const float* scales = nullptr;     // per edge, 1 / its length: a unit normal, to float precision
    const ScreenHull* hull = nullptr;  // its mesh's outline, when the mesh is opaque and convex
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // bounds
    Line2 inverse_depth;                    // 1 / depth = a·x + b·y + c
    std::uint64_t order = 0;  // the object, then the polygon: equal depths put the smaller object first
    double opacity = 1.0;
    std::array<float, 3> shaded{};  // the colour shaded, premultiplied by a coverage of 1
    std::int32_t count = 0;
    bool holdout = false;

    double depth_key(const Point2& p) const { return inverse_depth.at(p); }
    std::uint32_t object() const { return std::uint32_t(order >> 32); }
    Vec3 colour() const { return {shaded[0], shaded[1], shaded[2]}; }
    // Edge i, from vertex i, with the inside on its left. Its normal is unit to float
    // precision, which scales the split's tolerance by no more than that.
    Line2 edge(int i) const {
        const Point2& a = vertices[i];
        const Point2& b = vertices[i + 1 == count ? 0 : i + 1];
        const double k = scales[i];
        const double nx = (a.y - b.y) * k, ny = (b.x - a.x) * k;
        return {nx, ny, -(nx * a.x + ny * a.y)};
    }
};

// 1 / the length of the edge from a to b.
float edge_scale(const Point2& a, const Point2& b) { return float(1.0 / std::hypot(b.x - a.x, b.y - a.y)); }

// Whether `a` is in front of `b` at `p`: nearer (larger 1/depth), or as near and first.
bool in_front(const ScreenPolygon& a, const ScreenPolygon& b, const Point2& p) {
    const double wa = a.depth_key(p), wb = b.depth_key(p);
    return wa > wb || (wa == wb && a.order < b.order);
}
// Everywhere on a convex face, since the difference of depths is affine.
bool in_front_everywhere(const ScreenPolygon& a, const ScreenPolygon& b, const ConvexPolygon& face) {
    for (int i = 0; i < face.size(); ++i)
        if (!in_front(a, b, face[i])) return false;
    return true;
}

// The polygons of some objects at one instant, with the pools they point into. Made on one
// thread; never moved once made.
struct Part {
    std::vector<Point2> vertices;
    std::vector<float> scales;  // one per vertex
    std::vector<ScreenHull> hulls;
    std::vector<Line2> hull_edges;
    std::vector<Point2> hull_corners;  // one per hull edge
    std::vector<ScreenPolygon> polygons;
};

// The polygons of one instant: parts of 16 objects each, in object order.
struct Instant {
    std::vector<Part> parts;
    std::vector<std::vector<const ScreenPolygon*>> tiles;  // polygons reaching each tile (with its margin)
};

struct Face {
    ConvexPolygon polygon;
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    std::vector<const ScreenPolygon*> cover;
    const ScreenPolygon* front = nullptr;  // opaque, in front of the whole cover everywhere
    bool whole = true;                     // still the whole pixel

    void set(const ConvexPolygon& p) {
        polygon = p;
        polygon.bounds(x0, y0, x1, y1);
    }
};

// Faces of one pixel that see the same shares.
struct Group {
    SampleValue value;  // colour: per unit of coverage, averaged over the faces by area
    double area = 0.0;
    std::vector<std::size_t> faces;
};

// An opaque convex mesh's part of a pixel, standing in for the mesh's triangles there.
struct StandIn {
    const ScreenHull* hull = nullptr;
    ScreenPolygon polygon;
    std::array<Point2, ConvexPolygon::kCapacity> vertices;
    std::array<float, ConvexPolygon::kCapacity> scales;
};

// What a pixel's passes that saw one set of shares over the whole pixel add up to: spread once
// by the whole pixel's filter weights when the tile is done, not at every pass.
struct UniformSum {
    SampleValue sum;  // colour, alpha, transmittance, held and shares, each times the weight
    double weight = 0.0;

    void add(const SampleValue& v, double w) {
        sum.colour += v.colour * w;
        sum.alpha += v.alpha * w;
        sum.transmittance += v.transmittance * w;
        sum.held += v.held * w;
        for (const SampleValue::Share& share : v.shares) {
            auto it = std::find_if(sum.shares.begin(), sum.shares.end(),
                                   [&](const SampleValue::Share& s) { return s.object == share.object; });
            if (it == sum.shares.end())
                sum.shares.push_back({share.object, share.fraction * w});
            else
                it->fraction += share.fraction * w;
        }
        weight += w;
    }
};

struct ScanScratch {
    std::vector<UniformSum> uniform;  // per cell of the tile's region
    SampleValue spread;
    std::vector<const ScreenHull*> hulls;            // the meshes in the pixel
    std::vector<std::pair<double, double>> ranges;  // 1/depth over each polygon's part, as `order`
    std::vector<StandIn> stand_ins;
    std::vector<Group> groups;
    std::size_t group_count = 0;
    SampleValue value;
    std::vector<const ScreenPolygon*> front_to_back;
    std::vector<const ScreenPolygon*> fixed, moving;  // a tile's, sorted by top
    std::vector<double> row_weights;
    std::vector<const ScreenPolygon*> candidates;
    std::vector<const ScreenPolygon*> active;
    std::vector<std::vector<const ScreenPolygon*>> cells;  // per column of the row
    std::vector<std::pair<double, const ScreenPolygon*>> order;
    std::vector<Face> faces;
    std::size_t face_count = 0;

    std::size_t new_face() {
        if (face_count == faces.size()) faces.emplace_back();
        Face& f = faces[face_count];
        f.cover.clear();
        f.front = nullptr;
        f.whole = false;
        return face_count++;
    }
};

}  // namespace

class ScanlinePlan {
public:
    ScanlinePlan(const Job& job, int threads);

    std::size_t instant_count() const { return samples_.size(); }
    std::size_t polygon_count() const { return polygons_; }

    void render_tile(Job& job, std::size_t tile_index, Scratch& s) const;

private:
    void project_objects(const Job& job, const std::size_t* objects, std::size_t object_count, double time,
                         double lens_x, double lens_y, Part& out) const;
    void bucket(Instant& instant) const;
    // The weight of pixel (x, y)'s render at pass `pass`: an instant, or -1 for the render
    // without moving polygons, which stands for every instant no moving polygon reaches there.
    double pass_weight(int x, int y, int pass) const;
    bool tile_has_pass(std::size_t tile, int pass) const;
    void resolve_cell(const Job& job, int cx, int cy, double weight, const Box& tile,
                      std::vector<const ScreenPolygon*>& polygons, ScanScratch& sc, Scratch& s,
                      TileStats& stats) const;
    // Opaque convex meshes apart in depth from the rest of the pixel give way to their outlines.
    void stand_in_for_meshes(int cx, int cy, ScanScratch& sc, TileStats& stats) const;
    void shade_into(const Face& face, SampleValue& v, ScanScratch& sc) const;
    void splat(const Job& job, int cx, int cy, double weight, const Box& tile, ScanScratch& sc, Scratch& s) const;
    template <typename F>
    void for_each_reached(int cx, int cy, const Box& tile, F&& f) const;

    const Filter filter_;
    const bool radial_;  // the filter's support is its circle, not its square
    const int threads_;
    int margin_ = 0;
    Box data_;
    Box reach_;  // the pixel squares any output pixel's filter reaches
    int tile_size_ = 32;
    int tiles_across_ = 1;
    int tiles_down_ = 1;
    Instant fixed_;                 // what is the same at every instant
    std::vector<Instant> samples_;  // what each instant adds: moving objects, or all with a lens
    bool all_dynamic_ = false;      // a lens: every pixel differs at every instant
    bool moving_ = false;           // some object moves
    // Up to 64 instants: [reach pixel] bit i when a moving polygon's box reaches it at instant i,
    // and per tile the same over its reach. More instants: [reach pixel] whether any does.
    std::vector<std::uint64_t> touched_, tile_touched_;
    std::vector<char> dynamic_, tile_dynamic_;
    std::vector<double> whole_weights_;  // the filter over a whole pixel, [(dy + m)(2m + 1) + dx + m]
    std::size_t polygons_ = 0;
};

ScanlinePlan::ScanlinePlan(const Job& job, int threads)
    : filter_(job.scene.render.filter), radial_(std::holds_alternative<GaussianFilter>(filter_)), threads_(threads) {
    const Scene& scene = job.scene;
    margin_ = job.margin;
    data_ = scene.data_window();
    reach_ = Box{data_.xmin - margin_, data_.ymin - margin_, data_.xmax + margin_, data_.ymax + margin_};
    tile_size_ = scene.render.tile_size;
    tiles_across_ = (data_.width() + tile_size_ - 1) / tile_size_;
    tiles_down_ = (data_.height() + tile_size_ - 1) / tile_size_;
    for (int dy = -margin_; dy <= margin_; ++dy)
        for (int dx = -margin_; dx <= margin_; ++dx)
            whole_weights_.push_back(
                integrate_filter(filter_, ConvexPolygon::rectangle(0, 0, 1, 1), {dx + 0.5, dy + 0.5}));

    const bool lens = job.camera.lens_radius() > 0.0;
    std::vector<std::size_t> still, moving;
    for (std::size_t o = 0; o < scene.objects.size(); ++o)
        (scene.objects[o].motion.moving() || lens ? moving : still).push_back(o);
    // One exact render when nothing moves and the camera is a pinhole; else n² instants, time
    // stratified and the lens n × n stratified, paired by a permutation (sampler.h), each
    // weighed equally as the ray caster weighs its time and lens samples.
    const int n = scene.render.samples;
    const int count = moving.empty() ? 1 : n * n;
    PixelSampler sampler(n, scene.render.seed);
    sampler.start_pixel(0, 0);
    // Every instant's view: its time and lens position.
    struct View {
        Instant* out;
        const std::vector<std::size_t>* objects;
        double time, lens_x, lens_y;
    };
    std::vector<View> views{{&fixed_, &still, 0.0, 0.0, 0.0}};
    samples_.resize(std::size_t(count));
    for (int i = 0; i < count; ++i) {
        const CameraSample cs = sampler.sample(i);
        double lx = 0.0, ly = 0.0;
        if (lens) {
            concentric_disc(cs.lens_u, cs.lens_v, lx, ly);
            lx *= job.camera.lens_radius();
            ly *= job.camera.lens_radius();
        }
        views.push_back({&samples_[std::size_t(i)], &moving, job.camera.shutter_time(cs.time), lx, ly});
    }
    // Parts of 16 objects of every view, on every thread at once. A polygon's order key comes
    // from its object and its place in the part, so nothing depends on the thread count.
    constexpr std::size_t kPart = 16;
    std::vector<std::pair<std::size_t, std::size_t>> jobs;  // (view, part)
    for (std::size_t v = 0; v < views.size(); ++v) {
        const std::size_t parts = (views[v].objects->size() + kPart - 1) / kPart;
        views[v].out->parts.resize(parts);
        for (std::size_t c = 0; c < parts; ++c) jobs.emplace_back(v, c);
    }
    parallel_chunks(0, int(jobs.size()), 1, threads_, [&](int from, int to, int) {
        for (int j = from; j < to; ++j) {
            const auto [v, c] = jobs[std::size_t(j)];
            const View& view = views[v];
            const std::size_t begin = c * kPart;
            const std::size_t end = std::min(view.objects->size(), begin + kPart);
            project_objects(job, view.objects->data() + begin, end - begin, view.time, view.lens_x, view.lens_y,
                            view.out->parts[c]);
        }
    });
    for (const View& view : views)
        for (const Part& part : view.out->parts) polygons_ += part.polygons.size();
    parallel_chunks(0, int(views.size()), 1, threads_, [&](int from, int to, int) {
        for (int v = from; v < to; ++v) bucket(*views[std::size_t(v)].out);
    });
    // A pixel no moving polygon reaches at an instant is there what the still polygons make: one
    // render without the moving ones stands for all such instants, weighted by their number.
    all_dynamic_ = lens;
    moving_ = !moving.empty();
    if (moving_ && !lens) {
        const std::size_t tiles = std::size_t(tiles_across_) * tiles_down_;
        const bool bits = count <= 64;
        (bits ? touched_.assign(std::size_t(reach_.width()) * reach_.height(), 0)
              : dynamic_.assign(std::size_t(reach_.width()) * reach_.height(), 0));
        (bits ? tile_touched_.assign(tiles, 0) : tile_dynamic_.assign(tiles, 0));
        for (std::size_t i = 0; i < samples_.size(); ++i) {
            const Instant& instant = samples_[i];
            for (const Part& part : instant.parts)
                for (const ScreenPolygon& p : part.polygons) {
                    const int x0 = pixel_floor(p.x0, reach_.xmin, reach_.xmax + 1);
                    const int x1 = std::min(reach_.xmax, pixel_ceil(p.x1, reach_.xmin, reach_.xmax + 1) - 1);
                    const int y0 = pixel_floor(p.y0, reach_.ymin, reach_.ymax + 1);
                    const int y1 = std::min(reach_.ymax, pixel_ceil(p.y1, reach_.ymin, reach_.ymax + 1) - 1);
                    for (int y = y0; y <= y1; ++y)
                        for (int x = x0; x <= x1; ++x) {
                            const std::size_t at = std::size_t(y - reach_.ymin) * reach_.width() + std::size_t(x - reach_.xmin);
                            if (bits)
                                touched_[at] |= std::uint64_t(1) << i;
                            else
                                dynamic_[at] = 1;
                        }
                }
            for (std::size_t t = 0; t < tiles; ++t)
                if (!instant.tiles[t].empty()) {
                    if (bits)
                        tile_touched_[t] |= std::uint64_t(1) << i;
                    else
                        tile_dynamic_[t] = 1;
                }
        }
    }
}

double ScanlinePlan::pass_weight(int x, int y, int pass) const {
    const double instants = double(samples_.size());
    if (all_dynamic_) return pass < 0 ? 0.0 : 1.0 / instants;
    if (!moving_) return pass < 0 ? 1.0 : 0.0;
    const std::size_t at = std::size_t(y - reach_.ymin) * reach_.width() + std::size_t(x - reach_.xmin);
    if (!touched_.empty()) {
        const std::uint64_t bits = touched_[at];
        if (pass < 0) return (instants - double(std::popcount(bits))) / instants;
        return (bits >> pass) & 1 ? 1.0 / instants : 0.0;
    }
    if (pass < 0) return dynamic_[at] ? 0.0 : 1.0;
    return dynamic_[at] ? 1.0 / instants : 0.0;
}

bool ScanlinePlan::tile_has_pass(std::size_t tile, int pass) const {
    if (pass < 0) return !all_dynamic_;
    if (all_dynamic_) return true;
    if (!moving_) return false;
    if (!tile_touched_.empty()) return (tile_touched_[tile] >> pass) & 1;
    return tile_dynamic_[tile] != 0;
}

void ScanlinePlan::project_objects(const Job& job, const std::size_t* objects, std::size_t object_count,
                                   double time, double lens_x, double lens_y, Part& out) const {
    const Scene& scene = job.scene;
    const CameraRays& camera = job.camera;
    const double th = camera.tan_half_fov();
    const double w = scene.camera.width, h = scene.camera.height;
    // Raster x = (sx − βx) / αx for the film tangent sx; likewise y (camera.cpp's rays).
    const double ax = 2.0 * th / w, bx = -th, ay = -2.0 * th / w, by = th * h / w;
    const double f = camera.focus_distance();
    const Vec3 lens{lens_x, lens_y, 0.0};
    const double rx0 = reach_.xmin, ry0 = reach_.ymin, rx1 = reach_.xmax + 1.0, ry1 = reach_.ymax + 1.0;
    const double ambient = scene.light.ambient;
    // The camera's frame is orthonormal, so shading in it equals shading in the world.
    const Vec3 light{dot(job.light, camera.right()), dot(job.light, camera.up()), dot(job.light, camera.forward())};

    const auto to_camera = [&](const Vec3& p) {
        const Vec3 d = p - camera.position();
        return Vec3{dot(d, camera.right()), dot(d, camera.up()), dot(d, camera.forward())};
    };
    // Through the lens point onto the plane in focus, then onto the film as the pinhole sees it.
    const auto to_raster = [&](const Vec3& p) {
        const double sx = (p.x - lens.x) / p.z + lens.x / f;
        const double sy = (p.y - lens.y) / p.z + lens.y / f;
        return Point2{(sx - bx) / ax, (sy - by) / ay};
    };

    std::uintptr_t hull_tag = 0;  // one more than the hull's index, for the polygons being added
    // A planar convex polygon in camera space; `raster` its corners projected, when all lie in
    // front of the near plane.
    const auto add_polygon = [&](std::size_t object, const Vec3* c, const Point2* raster, int n, bool cull_back) {
        const Vec3 normal = cross(c[1] - c[0], c[2] - c[0]);
        // The camera's frame (right, up, forward) is left-handed, so this cross product points
        // inward for a triangle wound outward: it faces the lens when it points away from it.
        if (cull_back && dot(normal, c[0] - lens) <= 0.0) return;
        // 1/depth over the film, from the plane n·p = d through the lens point L and the ray
        // direction D(x, y) = (sx − Lx/f, sy − Ly/f, 1): w = n·D / (d − n·L), affine in x and y.
        const double k = dot(normal, c[0]) - dot(normal, lens);
        if (k == 0.0) return;  // the plane passes through the lens point: seen edge-on
        Point2 corners[ConvexPolygon::kCapacity];
        int count = 0;
        if (raster) {
            // The common case, without copying polygons: all in front, and inside the reach.
            for (int i = 0; i < n; ++i) corners[i] = raster[i];
            count = n;
        } else {
            Vec3 clipped[8];
            int m = 0;
            for (int i = 0; i < n; ++i) {
                const Vec3& p = c[i];
                const Vec3& q = c[(i + 1) % n];
                if (p.z >= kNear) clipped[m++] = p;
                if ((p.z >= kNear) != (q.z >= kNear)) clipped[m++] = lerp(p, q, (kNear - p.z) / (q.z - p.z));
            }
            if (m < 3) return;
            for (int i = 0; i < m; ++i) corners[i] = to_raster(clipped[i]);
            count = m;
        }
        double twice = 0.0;
        double bx0 = corners[0].x, bx1 = bx0, by0 = corners[0].y, by1 = by0;
        for (int i = 1; i + 1 < count; ++i)
            twice += (corners[i].x - corners[0].x) * (corners[i + 1].y - corners[0].y) -
                     (corners[i].y - corners[0].y) * (corners[i + 1].x - corners[0].x);
        for (int i = 1; i < count; ++i) {
            bx0 = std::min(bx0, corners[i].x);
            bx1 = std::max(bx1, corners[i].x);
            by0 = std::min(by0, corners[i].y);
            by1 = std::max(by1, corners[i].y);
        }
        if (twice == 0.0 || bx1 <= rx0 || bx0 >= rx1 || by1 <= ry0 || by0 >= ry1) return;
        if (twice < 0.0) std::reverse(corners, corners + count);
        ScreenPolygon sp;
        sp.count = count;
        sp.vertices = reinterpret_cast<const Point2*>(out.vertices.size());  // an offset until the pool is full
        for (int i = 0; i < count; ++i) {
            const Point2& a = corners[i];
            const Point2& b = corners[i + 1 == count ? 0 : i + 1];
            out.vertices.push_back(a);
            out.scales.push_back(edge_scale(a, b));
        }
        sp.x0 = bx0;
        sp.y0 = by0;
        sp.x1 = bx1;
        sp.y1 = by1;
        sp.inverse_depth = {normal.x * ax / k, normal.y * ay / k,
                            (normal.x * (bx - lens.x / f) + normal.y * (by - lens.y / f) + normal.z) / k};
        sp.order = (std::uint64_t(object) << 32) | std::uint64_t(out.polygons.size() & 0xffffffffu);
        sp.hull = reinterpret_cast<const ScreenHull*>(hull_tag);
        const Material& material = scene.materials[scene.objects[object].material];
        sp.opacity = material.opacity;
        sp.holdout = job.holdout[object] != 0;
        const double lambert = std::abs(dot(normalize(normal), light));
        const Vec3 colour = material.colour * (ambient + (1.0 - ambient) * lambert);
        sp.shaded = {float(colour.x), float(colour.y), float(colour.z)};
        out.polygons.push_back(sp);
    };

    // Room in the pools for every polygon of these objects as the mesh has it, reserved once:
    // growing them would touch (and fault in) about twice the memory. Polygons the near plane
    // cuts can have a corner more, and grow them past it; pointers are made only at the end.
    std::size_t most_polygons = 0, most_corners = 0;
    for (std::size_t index = 0; index < object_count; ++index) {
        const Object& object = scene.objects[objects[index]];
        if (const auto* shared = std::get_if<std::shared_ptr<const Mesh>>(&object.shape)) {
            const Mesh& m = **shared;
            most_polygons += m.triangles.size() - m.quads.size();
            most_corners += 3 * m.triangles.size() - 2 * m.quads.size();
        } else {
            most_polygons += 1;
            most_corners += 5;  // a quad, cut by the near plane at most
        }
    }
    out.polygons.reserve(most_polygons);
    out.vertices.reserve(most_corners);
    out.scales.reserve(most_corners);

    std::vector<Vec3> cam;
    std::vector<Point2> raster;
    std::vector<Point2> points, hull;
    std::vector<char> seen;  // per corner: 1 on a face towards the lens, 2 away, 3 both
    for (std::size_t index = 0; index < object_count; ++index) {
        const std::size_t o = objects[index];
        const Object& object = scene.objects[o];
        const Affine to_world = object_to_world(object.motion.at(time));
        if (const auto* quad = std::get_if<Quad>(&object.shape)) {
            const double x = 0.5 * quad->width, y = 0.5 * quad->height;
            const Vec3 c[4] = {to_camera(to_world.point({-x, -y, 0})), to_camera(to_world.point({x, -y, 0})),
                               to_camera(to_world.point({x, y, 0})), to_camera(to_world.point({-x, y, 0}))};
            add_polygon(o, c, nullptr, 4, false);
            continue;
        }
        const auto* shared = std::get_if<std::shared_ptr<const Mesh>>(&object.shape);
        if (!shared) throw Error(scene.file.string(), "scanline", "a sphere or disc was not tessellated");
        const Mesh& m = **shared;
        // A mirroring transform turns the winding inside out.
        const auto& l = to_world.linear;
        const double det = l[0][0] * (l[1][1] * l[2][2] - l[1][2] * l[2][1]) -
                           l[0][1] * (l[1][0] * l[2][2] - l[1][2] * l[2][0]) +
                           l[0][2] * (l[1][0] * l[2][1] - l[1][1] * l[2][0]);
        // Back faces of an opaque closed mesh are always hidden by its front faces, but from
        // inside it every triangle faces away, and nothing is culled.
        bool cull = m.closed && scene.materials[object.material].opacity >= 1.0;
        cam.resize(m.vertices.size());
        raster.resize(m.vertices.size());
        bool all_in_front = true;
        for (std::size_t v = 0; v < m.vertices.size(); ++v) {
            cam[v] = to_camera(to_world.point(m.vertices[v]));
            if (cam[v].z >= kNear)
                raster[v] = to_raster(cam[v]);
            else
                all_in_front = false;
        }
        if (all_in_front && !m.vertices.empty()) {  // wholly outside the pixels rendered: nothing to add
            double x0 = raster[0].x, x1 = x0, y0 = raster[0].y, y1 = y0;
            for (const Point2& p : raster) {
                x0 = std::min(x0, p.x);
                x1 = std::max(x1, p.x);
                y0 = std::min(y0, p.y);
                y1 = std::max(y1, p.y);
            }
            if (x1 <= rx0 || x0 >= rx1 || y1 <= ry0 || y0 >= ry1) continue;
        }
        const Vec3 eye = camera.position() + camera.right() * lens.x + camera.up() * lens.y;
        if (cull && length(world_to_object(object.motion.at(time)).point(eye)) <= m.reach) cull = false;
        hull_tag = 0;
        if (cull && all_in_front) {
            // The outline: the convex hull of the projected corners (Andrew's monotone chain). Only
            // corners between faces towards and away from the lens can be on it.
            seen.assign(m.vertices.size(), 0);
            const auto mark = [&](const std::uint32_t* corner, int n) {
                const Vec3 normal = cross(cam[corner[1]] - cam[corner[0]], cam[corner[2]] - cam[corner[0]]);
                const char side = dot(normal, cam[corner[0]] - lens) > 0.0 ? 1 : 2;  // as add_polygon culls
                for (int i = 0; i < n; ++i) seen[corner[i]] |= side;
            };
            for (const auto& quad : m.quads) mark(quad.data(), 4);
            for (std::size_t t = 2 * m.quads.size(); t < m.triangles.size(); ++t) mark(m.triangles[t].data(), 3);
            points.clear();
            for (std::size_t v = 0; v < m.vertices.size(); ++v)
                if (seen[v] == 3) points.push_back(raster[v]);
            if (points.size() < 3) points.assign(raster.begin(), raster.end());
            std::sort(points.begin(), points.end(),
                      [](const Point2& a, const Point2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
            hull.resize(2 * points.size());
            std::size_t k = 0;
            const auto turn = [](const Point2& o2, const Point2& a, const Point2& b) {
                return (a.x - o2.x) * (b.y - o2.y) - (a.y - o2.y) * (b.x - o2.x);
            };
            for (std::size_t i = 0; i < points.size(); ++i) {
                while (k >= 2 && turn(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
                hull[k++] = points[i];
            }
            for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
                while (k >= lower && turn(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
                hull[k++] = points[i];
            }
            if (k > 3) {
                ScreenHull sh;
                sh.count = int(k - 1);
                sh.edges = reinterpret_cast<const Line2*>(out.hull_edges.size());
                for (std::size_t i = 0; i + 1 < k; ++i) {
                    const Point2& a = hull[i];
                    const Point2& b = hull[i + 1];
                    out.hull_corners.push_back(a);
                    out.hull_edges.push_back(edge_line(a, b));
                }
                for (std::size_t i = 0; i + 1 < k; ++i) {
                    sh.centre.x += hull[i].x / double(k - 1);
                    sh.centre.y += hull[i].y / double(k - 1);
                }
                sh.inner = std::numeric_limits<double>::infinity();
                for (std::size_t i = out.hull_edges.size() - (k - 1); i < out.hull_edges.size(); ++i)
                    sh.inner = std::min(sh.inner, out.hull_edges[i].at(sh.centre));
                sh.inner = std::max(0.0, sh.inner * (1.0 - 1e-9));
                out.hulls.push_back(sh);
                hull_tag = out.hulls.size();
            }
        }
        // Planar quads where the mesh has them, then the triangles they leave.
        for (std::array<std::uint32_t, 4> quad : m.quads) {
            if (det < 0.0) std::swap(quad[1], quad[3]);
            const Vec3 c[4] = {cam[quad[0]], cam[quad[1]], cam[quad[2]], cam[quad[3]]};
            bool front = true;
            for (std::uint32_t v : quad) front = front && cam[v].z >= kNear;
            const Point2 r[4] = {raster[quad[0]], raster[quad[1]], raster[quad[2]], raster[quad[3]]};
            add_polygon(o, c, front ? r : nullptr, 4, cull);
        }
        for (std::size_t t = 2 * m.quads.size(); t < m.triangles.size(); ++t) {
            const auto& tri = m.triangles[t];
            std::uint32_t i0 = tri[0], i1 = tri[1], i2 = tri[2];
            if (det < 0.0) std::swap(i1, i2);
            const Vec3 c[3] = {cam[i0], cam[i1], cam[i2]};
            const bool front = cam[i0].z >= kNear && cam[i1].z >= kNear && cam[i2].z >= kNear;
            const Point2 r[3] = {raster[i0], raster[i1], raster[i2]};
            add_polygon(o, c, front ? r : nullptr, 3, cull);
        }
        hull_tag = 0;
    }
    // Offsets become pointers once the pools are full. A hull's offset is one more than its
    // index, so that null stays null.
    for (ScreenHull& sh : out.hulls) {
        const auto first = reinterpret_cast<std::uintptr_t>(sh.edges);
        sh.edges = out.hull_edges.data() + first;
        sh.corners = out.hull_corners.data() + first;
    }
    for (ScreenPolygon& p : out.polygons) {
        const auto first = reinterpret_cast<std::uintptr_t>(p.vertices);
        p.vertices = out.vertices.data() + first;
        p.scales = out.scales.data() + first;
        if (p.hull) p.hull = out.hulls.data() + (reinterpret_cast<std::uintptr_t>(p.hull) - 1);
    }
}

void ScanlinePlan::bucket(Instant& instant) const {
    instant.tiles.assign(std::size_t(tiles_across_) * tiles_down_, {});
    const auto tile_of = [&](int cell, int origin) {
        const int d = cell - origin;  // floor division, for cells left of or above the window
        return d >= 0 ? d / tile_size_ : -((-d + tile_size_ - 1) / tile_size_);
    };
    for (const Part& part : instant.parts)
        for (const ScreenPolygon& p : part.polygons) {
            const int x0 = pixel_floor(p.x0, reach_.xmin, reach_.xmax + 1);
            const int x1 = pixel_ceil(p.x1, reach_.xmin, reach_.xmax + 1) - 1;
            const int y0 = pixel_floor(p.y0, reach_.ymin, reach_.ymax + 1);
            const int y1 = pixel_ceil(p.y1, reach_.ymin, reach_.ymax + 1) - 1;
            const int tx0 = std::max(0, tile_of(x0 - margin_, data_.xmin));
            const int tx1 = std::min(tiles_across_ - 1, tile_of(x1 + margin_, data_.xmin));
            const int ty0 = std::max(0, tile_of(y0 - margin_, data_.ymin));
            const int ty1 = std::min(tiles_down_ - 1, tile_of(y1 + margin_, data_.ymin));
            for (int ty = ty0; ty <= ty1; ++ty)
                for (int tx = tx0; tx <= tx1; ++tx) instant.tiles[std::size_t(ty) * tiles_across_ + tx].push_back(&p);
        }
}

void ScanlinePlan::render_tile(Job& job, std::size_t tile_index, Scratch& s) const {
    if (!s.method) s.method = std::make_shared<ScanScratch>();
    ScanScratch& sc = *static_cast<ScanScratch*>(s.method.get());
    const Box tile = job.tiles[tile_index];
    start_tile(job, tile, s);
    TileStats& stats = job.tile_stats[tile_index];
    const Box region{tile.xmin - margin_, tile.ymin - margin_, tile.xmax + margin_, tile.ymax + margin_};
    sc.cells.resize(std::size_t(region.width()));
    sc.uniform.resize(std::size_t(region.width()) * region.height());
    for (UniformSum& u : sc.uniform) {
        // Cleared in place: each cell keeps its shares' buffer from tile to tile.
        u.weight = 0.0;
        u.sum.colour = {};
        u.sum.alpha = u.sum.transmittance = u.sum.held = 0.0;
        u.sum.shares.clear();
    }

    const auto by_top = [](const ScreenPolygon* a, const ScreenPolygon* b) {
        return a->y0 < b->y0 || (a->y0 == b->y0 && a->order < b->order);
    };
    // What is the same at every instant is sorted once; each instant's own polygons are merged
    // in. Pass −1 renders the still polygons alone, then each instant where something moves.
    sc.fixed.assign(fixed_.tiles[tile_index].begin(), fixed_.tiles[tile_index].end());
    std::sort(sc.fixed.begin(), sc.fixed.end(), by_top);
    for (int pass = -1; pass < int(samples_.size()); ++pass) {
        if (!tile_has_pass(tile_index, pass)) continue;
        sc.moving.clear();
        if (pass >= 0)
            sc.moving.assign(samples_[std::size_t(pass)].tiles[tile_index].begin(),
                             samples_[std::size_t(pass)].tiles[tile_index].end());
        std::sort(sc.moving.begin(), sc.moving.end(), by_top);
        sc.candidates.resize(sc.fixed.size() + sc.moving.size());
        std::merge(sc.fixed.begin(), sc.fixed.end(), sc.moving.begin(), sc.moving.end(), sc.candidates.begin(), by_top);
        sc.active.clear();
        std::size_t next = 0;
        for (int y = region.ymin; y <= region.ymax; ++y) {
            const double top = y, bottom = y + 1.0;
            sc.row_weights.resize(std::size_t(region.width()));
            bool any = false;
            for (int x = region.xmin; x <= region.xmax; ++x)
                any |= (sc.row_weights[std::size_t(x - region.xmin)] = pass_weight(x, y, pass)) > 0.0;
            if (!any) continue;
            // The active list: polygons that reach into this row, in y order of their tops.
            while (next < sc.candidates.size() && sc.candidates[next]->y0 < bottom)
                sc.active.push_back(sc.candidates[next++]);
            std::erase_if(sc.active, [&](const ScreenPolygon* p) { return p->y1 <= top; });
            for (auto& cell : sc.cells) cell.clear();
            for (const ScreenPolygon* p : sc.active) {
                // The polygon's x extent within the row.
                double lo = std::numeric_limits<double>::infinity(), hi = -lo;
                for (int i = 0; i < p->count; ++i) {
                    const Point2& a = p->vertices[i];
                    const Point2& b = p->vertices[i + 1 == p->count ? 0 : i + 1];
                    if (a.y >= top && a.y <= bottom) {
                        lo = std::min(lo, a.x);
                        hi = std::max(hi, a.x);
                    }
                    for (double edge : {top, bottom})
                        if ((a.y < edge && b.y > edge) || (a.y > edge && b.y < edge)) {
                            const double x = a.x + (edge - a.y) / (b.y - a.y) * (b.x - a.x);
                            lo = std::min(lo, x);
                            hi = std::max(hi, x);
                        }
                }
                if (!(hi > lo)) continue;
                const int x0 = pixel_floor(lo, region.xmin, region.xmax + 1);
                const int x1 = std::min(region.xmax, pixel_ceil(hi, region.xmin, region.xmax + 1) - 1);
                for (int x = x0; x <= x1; ++x) sc.cells[std::size_t(x - region.xmin)].push_back(p);
            }
            for (int x = region.xmin; x <= region.xmax; ++x) {
                const double weight = sc.row_weights[std::size_t(x - region.xmin)];
                if (weight > 0.0) resolve_cell(job, x, y, weight, tile, sc.cells[std::size_t(x - region.xmin)], sc, s, stats);
            }
        }
    }
    // The passes each pixel saw whole, spread over the pixels its filter reaches.
    for (int y = region.ymin; y <= region.ymax; ++y)
        for (int x = region.xmin; x <= region.xmax; ++x) {
            const UniformSum& u = sc.uniform[std::size_t(y - region.ymin) * region.width() + (x - region.xmin)];
            if (u.weight == 0.0) continue;
            SampleValue& v = sc.spread;
            v.colour = u.sum.colour / u.weight;
            v.alpha = u.sum.alpha / u.weight;
            v.transmittance = u.sum.transmittance / u.weight;
            v.held = u.sum.held / u.weight;
            v.shares.clear();
            for (const SampleValue::Share& share : u.sum.shares) v.shares.push_back({share.object, share.fraction / u.weight});
            for_each_reached(x, y, tile,
                             [&](int, int, double whole, std::size_t at) {
                                 // As splat does: no weight is negative.
                                 if (whole > 0.0) accumulate(job, v, whole * u.weight, at, s);
                             });
        }
    finish_tile(job, tile_index, s);
}

namespace {

// The range of 1/depth over a polygon's part of the pixel: within its range over the pixel's
// corners and within its range over its own corners.
std::pair<double, double> depth_range(const ScreenPolygon& p, int cx, int cy) {
    double pixel_lo = std::numeric_limits<double>::infinity(), pixel_hi = -pixel_lo;
    double own_lo = pixel_lo, own_hi = pixel_hi;
    for (const Point2& c : {Point2{double(cx), double(cy)}, Point2{cx + 1.0, double(cy)}, Point2{double(cx), cy + 1.0},
                            Point2{cx + 1.0, cy + 1.0}}) {
        const double w = p.inverse_depth.at(c);
        pixel_lo = std::min(pixel_lo, w);
        pixel_hi = std::max(pixel_hi, w);
    }
    for (int i = 0; i < p.count; ++i) {
        const double w = p.inverse_depth.at(p.vertices[i]);
        own_lo = std::min(own_lo, w);
        own_hi = std::max(own_hi, w);
    }
    return {std::max(pixel_lo, own_lo), std::min(pixel_hi, own_hi)};
}

// Whether the opaque convex mesh of `hull` lies apart in depth from every polygon of other
// objects in the pixel, each of them wholly in front of it or wholly behind: then where its
// outline covers the pixel it hides what is behind and shows through what is in front, whichever
// of its triangles are where. Its triangles in the pixel are its front there. Gives the least
// 1/depth of that front, a depth at which one polygon can stand in for them.
bool apart_in_depth(const ScreenHull* hull, const ScanScratch& sc, double& front) {
    front = std::numeric_limits<double>::infinity();
    double back = -front;  // the mesh's front lies within [front, back] in 1/depth
    for (std::size_t i = 0; i < sc.order.size(); ++i)
        if (sc.order[i].second->hull == hull) {
            front = std::min(front, sc.ranges[i].first);
            back = std::max(back, sc.ranges[i].second);
        }
    for (std::size_t i = 0; i < sc.order.size(); ++i) {
        if (sc.order[i].second->hull == hull) continue;
        const auto [lo, hi] = sc.ranges[i];
        if (!(hi < front || lo > back)) return false;
    }
    return true;
}

// The part of the pixel inside a hull. Only edges whose segments reach the pixel can bound
// it there, so only they cut it; a pixel they miss lies wholly inside or wholly outside. False
// when so many edges reach the pixel that the part could outgrow a polygon's corners (a sphere
// of a few pixels at the segment cap): the polygons then take the pixel as usual.
bool pixel_in_hull(const ScreenHull& hull, int cx, int cy, ConvexPolygon& part) {
    part = ConvexPolygon::rectangle(cx, cy, cx + 1.0, cy + 1.0);
    int touched = 0;
    for (int i = 0; i < hull.count && !part.empty(); ++i) {
        const Point2& a = hull.corners[i];
        const Point2& b = hull.corners[i + 1 == hull.count ? 0 : i + 1];
        if (std::max(a.x, b.x) <= cx || std::min(a.x, b.x) >= cx + 1.0 || std::max(a.y, b.y) <= cy ||
            std::min(a.y, b.y) >= cy + 1.0)
            continue;
        if (++touched > ConvexPolygon::kCapacity - 8) return false;
        part = clip(part, hull.edges[i]);
    }
    if (!touched && !hull.contains_square(cx + 0.5, cy + 0.5, cx + 0.5, cy + 0.5)) part.clear();
    return true;
}

bool contains(const ScreenPolygon& p, const Point2& at) {
    for (int i = 0; i < p.count; ++i)
        if (p.edge(i).at(at) < 0.0) return false;
    return true;
}

}  // namespace

void ScanlinePlan::stand_in_for_meshes(int cx, int cy, ScanScratch& sc, TileStats& stats) const {
    sc.hulls.clear();
    for (const auto& [key, p] : sc.order)
        if (p->hull && std::find(sc.hulls.begin(), sc.hulls.end(), p->hull) == sc.hulls.end()) sc.hulls.push_back(p->hull);
    if (sc.hulls.empty()) return;
    sc.ranges.clear();
    for (const auto& [key, p] : sc.order) sc.ranges.push_back(depth_range(*p, cx, cy));
    // Decided on the polygons as they came, so that one mesh's stand-in does not change
    // another's test; then all are swapped in at once.
    sc.stand_ins.resize(sc.hulls.size());
    std::size_t taken = 0;
    for (const ScreenHull* hull : sc.hulls) {
        double front = 0.0;
        if (!apart_in_depth(hull, sc, front)) continue;
        ConvexPolygon part;
        if (hull->contains_square(cx, cy, cx + 1.0, cy + 1.0))
            part = ConvexPolygon::rectangle(cx, cy, cx + 1.0, cy + 1.0);
        else if (!pixel_in_hull(*hull, cx, cy, part))
            continue;
        // Its part of the pixel, at the depth of its front; its triangle under the part's
        // centre shades it (docs/renderer.md: the beauty's one approximation here).
        const Point2 middle = part.empty() ? Point2{cx + 0.5, cy + 0.5} : part.centroid();
        const ScreenPolygon* shade = nullptr;
        for (const auto& [key, p] : sc.order)
            if (p->hull == hull && (!shade || contains(*p, middle))) {
                shade = p;
                if (contains(*p, middle)) break;
            }
        StandIn& in = sc.stand_ins[taken++];
        in.hull = hull;
        in.polygon = *shade;
        in.polygon.count = part.size();
        for (int i = 0; i < part.size(); ++i) {
            in.vertices[std::size_t(i)] = part[i];
            in.scales[std::size_t(i)] = edge_scale(part[i], part[i + 1 == part.size() ? 0 : i + 1]);
        }
        in.polygon.vertices = in.vertices.data();
        in.polygon.scales = in.scales.data();
        part.bounds(in.polygon.x0, in.polygon.y0, in.polygon.x1, in.polygon.y1);
        in.polygon.inverse_depth = {0.0, 0.0, front};
        ++stats.outline_pixels;
    }
    for (std::size_t t = 0; t < taken; ++t) {
        const StandIn& in = sc.stand_ins[t];
        std::erase_if(sc.order, [&](const auto& entry) { return entry.second->hull == in.hull; });
        if (in.polygon.count < 3) continue;
        // In the order of the rest, nearest first, so that what it hides is cut by nothing.
        const std::pair<double, const ScreenPolygon*> entry{in.polygon.inverse_depth.c, &in.polygon};
        const auto at = std::find_if(sc.order.begin(), sc.order.end(), [&](const auto& e) { return e.first < entry.first; });
        sc.order.insert(at, entry);
    }
}

void ScanlinePlan::resolve_cell(const Job& job, int cx, int cy, double weight, const Box& tile,
                                std::vector<const ScreenPolygon*>& polygons, ScanScratch& sc, Scratch& s,
                                TileStats& stats) const {
    // Nearest first at the pixel's centre, so that opaque polygons hide early and those
    // behind them cut nothing.
    const Point2 centre{cx + 0.5, cy + 0.5};
    sc.order.clear();
    for (const ScreenPolygon* p : polygons) sc.order.emplace_back(p->depth_key(centre), p);
    std::sort(sc.order.begin(), sc.order.end(), [](const auto& a, const auto& b) {
        return a.first > b.first || (a.first == b.first && a.second->order < b.second->order);
    });

    sc.face_count = 0;
    {
        Face& f = sc.faces[sc.new_face()];
        f.set(ConvexPolygon::rectangle(cx, cy, cx + 1.0, cy + 1.0));
        f.whole = true;
    }
    stand_in_for_meshes(cx, cy, sc, stats);
    ConvexPolygon inside, outside;
    for (const auto& [key, p] : sc.order) {
        const std::size_t before = sc.face_count;
        for (std::size_t fi = 0; fi < before; ++fi) {
            {
                const Face& f = sc.faces[fi];
                if (f.x1 <= p->x0 || f.x0 >= p->x1 || f.y1 <= p->y0 || f.y0 >= p->y1) continue;
                if (f.front && in_front_everywhere(*f.front, *p, f.polygon)) continue;
            }
            // A face wholly outside one of the polygon's edges does not meet it: cutting it by the
            // edges before that one would split it for nothing.
            {
                const ConvexPolygon& face = sc.faces[fi].polygon;
                bool misses = false;
                for (int e = 0; e < p->count && !misses; ++e) misses = side_of(face, p->edge(e)) == Side::Outside;
                if (misses) continue;
            }
            // The face itself until the first cut (most polygons cover a face whole), then what
            // is left of it.
            ConvexPolygon rest;
            const ConvexPolygon* current = &sc.faces[fi].polygon;
            bool cut = false, outside_all = false;
            for (int e = 0; e < p->count && !outside_all; ++e) {
                const Line2 edge = p->edge(e);
                switch (side_of(*current, edge)) {
                    case Side::Inside: break;
                    case Side::Outside: outside_all = true; break;
                    case Side::Across: {
                        split(*current, edge, inside, outside);
                        current = &rest;
                        if (!outside.empty()) {
                            const std::size_t n = sc.new_face();
                            Face& o = sc.faces[n];
                            const Face& f = sc.faces[fi];
                            o.set(outside);
                            o.cover = f.cover;
                            o.front = f.front;
                            cut = true;
                        }
                        rest = inside;
                        if (rest.empty()) outside_all = true;
                        break;
                    }
                }
            }
            if (outside_all) {
                if (!cut) continue;  // the face lies outside the polygon: unchanged
                // What was left lies outside too (rounding): it keeps the old cover.
                Face& f = sc.faces[fi];
                if (!rest.empty()) {
                    f.set(rest);
                    f.whole = false;
                } else {
                    std::swap(sc.faces[fi], sc.faces[sc.face_count - 1]);
                    --sc.face_count;
                }
                continue;
            }
            Face& f = sc.faces[fi];
            if (cut) {
                f.set(rest);
                f.whole = false;
            }
            // The face is inside the polygon now.
            if (f.front && in_front_everywhere(*f.front, *p, f.polygon)) continue;
            bool hides_all = p->opacity >= 1.0;
            for (std::size_t c = 0; c < f.cover.size() && hides_all; ++c)
                hides_all = in_front_everywhere(*p, *f.cover[c], f.polygon);
            if (hides_all) {
                f.cover.assign(1, p);
                f.front = p;
            } else {
                f.cover.push_back(p);
                f.front = nullptr;
            }
        }
    }

    // Faces whose covering polygons cross in depth are split where they cross; then each
    // face's order is one, and it is emitted. Split-off faces join the end of the list.
    for (std::size_t fi = 0; fi < sc.face_count; ++fi) {
        for (;;) {
            Face& f = sc.faces[fi];
            if (f.cover.size() < 2) break;
            // Those behind an opaque one everywhere do not count.
            std::erase_if(f.cover, [&](const ScreenPolygon* q) {
                for (const ScreenPolygon* o : f.cover)
                    if (o != q && o->opacity >= 1.0 && in_front_everywhere(*o, *q, f.polygon)) return true;
                return false;
            });
            // A split may grow the faces and move them: after one, nothing reads `f` again.
            bool crossed = false;
            for (std::size_t i = 0; !crossed && i < f.cover.size(); ++i)
                for (std::size_t j = i + 1; !crossed && j < f.cover.size(); ++j) {
                    const Line2& a = f.cover[i]->inverse_depth;
                    const Line2& b = f.cover[j]->inverse_depth;
                    const Line2 difference{a.a - b.a, a.b - b.b, a.c - b.c};
                    // Most pairs keep one order over the face: the signs say so without a root.
                    bool above = false, below = false;
                    for (int v = 0; v < f.polygon.size(); ++v) {
                        const double d = difference.at(f.polygon[v]);
                        above |= d > 0.0;
                        below |= d < 0.0;
                    }
                    if (!above || !below) continue;
                    const Line2 equal = difference.normalised();
                    if (equal.a == 0.0 && equal.b == 0.0) continue;  // parallel: one order
                    if (side_of(f.polygon, equal) != Side::Across) continue;
                    split(f.polygon, equal, inside, outside);
                    if (inside.empty() || outside.empty()) continue;
                    const std::size_t n = sc.new_face();
                    Face& o = sc.faces[n];
                    Face& g = sc.faces[fi];
                    o.set(outside);
                    o.cover = g.cover;
                    g.set(inside);
                    g.whole = false;
                    crossed = true;
                }
            if (!crossed) break;
        }
        ++stats.fragments;
    }
    splat(job, cx, cy, weight, tile, sc, s);
}

void ScanlinePlan::splat(const Job& job, int cx, int cy, double weight, const Box& tile, ScanScratch& sc,
                         Scratch& s) const {
    // Faces that see the same IDs with the same shares are one group: their coverage is one.
    // The group of most faces takes what the others leave of the pixel's filter weight, so a
    // pixel inside one object integrates nothing. Within a group the beauty's shading is averaged
    // by area.
    sc.group_count = 0;
    std::size_t largest = 0;
    for (std::size_t fi = 0; fi < sc.face_count; ++fi) {
        const Face& face = sc.faces[fi];
        SampleValue& v = sc.value;
        sc.order.clear();
        shade_into(face, v, sc);
        const double area = face.polygon.area();
        std::size_t g = 0;
        for (; g < sc.group_count; ++g) {
            const SampleValue& w = sc.groups[g].value;
            if (w.transmittance != v.transmittance || w.held != v.held || w.shares.size() != v.shares.size())
                continue;
            bool same = true;
            for (std::size_t i = 0; i < v.shares.size() && same; ++i)
                same = v.shares[i].object == w.shares[i].object && v.shares[i].fraction == w.shares[i].fraction;
            if (same) break;
        }
        if (g == sc.group_count) {
            if (sc.group_count == sc.groups.size()) sc.groups.emplace_back();
            Group& n = sc.groups[sc.group_count++];
            n.value.shares.assign(v.shares.begin(), v.shares.end());
            n.value.transmittance = v.transmittance;
            n.value.held = v.held;
            n.value.alpha = v.alpha;
            n.value.colour = {};
            n.area = 0.0;
            n.faces.clear();
        }
        Group& group = sc.groups[g];
        group.value.colour += v.colour * area;
        group.area += area;
        group.faces.push_back(fi);
        // The group of most faces takes the rest, so that the fewest faces are integrated.
        const Group& best = sc.groups[largest];
        if (group.faces.size() > best.faces.size() || (group.faces.size() == best.faces.size() && group.area > best.area))
            largest = g;
    }
    for (std::size_t g = 0; g < sc.group_count; ++g)
        if (sc.groups[g].area > 0.0) sc.groups[g].value.colour = sc.groups[g].value.colour / sc.groups[g].area;
    if (sc.group_count == 1) {
        sc.uniform[std::size_t(cy - (tile.ymin - margin_)) * (tile.width() + 2 * margin_) + (cx - (tile.xmin - margin_))]
            .add(sc.groups[0].value, weight);
        return;
    }

    const double r = filter_radius(filter_);
    for_each_reached(cx, cy, tile, [&](int px, int py, double whole, std::size_t at) {
        double rest = whole;
        for (std::size_t g = 0; g < sc.group_count; ++g) {
            if (g == largest) continue;
            double integral = 0.0;
            for (std::size_t fi : sc.groups[g].faces) {
                // Faces the filter's support misses weigh nothing; their boxes say so first.
                const Face& face = sc.faces[fi];
                const double gx = std::max({face.x0 - (px + 0.5), 0.0, (px + 0.5) - face.x1});
                const double gy = std::max({face.y0 - (py + 0.5), 0.0, (py + 0.5) - face.y1});
                if (gx >= r || gy >= r || (radial_ && gx * gx + gy * gy >= r * r)) continue;
                integral += integrate_filter(filter_, face.polygon, {px + 0.5, py + 0.5});
            }
            // A sliver's quadrature can round below 0: no weight is negative.
            if (integral <= 0.0) continue;
            rest -= integral;
            accumulate(job, sc.groups[g].value, integral * weight, at, s);
        }
        if (rest > 0.0) accumulate(job, sc.groups[largest].value, rest * weight, at, s);
    });
}

template <typename F>
void ScanlinePlan::for_each_reached(int cx, int cy, const Box& tile, F&& f) const {
    // Every output pixel of the tile whose filter, over (p + ½ − r, p + ½ + r), reaches the pixel,
    // with the filter's integral over the whole pixel and the output pixel's place in the tile.
    const double r = filter_radius(filter_);
    const int px0 = std::max({tile.xmin, cx - margin_, int(std::floor(cx - 0.5 - r)) + 1});
    const int px1 = std::min({tile.xmax, cx + margin_, int(std::ceil(cx + 0.5 + r)) - 1});
    const int py0 = std::max({tile.ymin, cy - margin_, int(std::floor(cy - 0.5 - r)) + 1});
    const int py1 = std::min({tile.ymax, cy + margin_, int(std::ceil(cy + 0.5 + r)) - 1});
    const int span = 2 * margin_ + 1;
    const int w = tile.width();
    for (int py = py0; py <= py1; ++py)
        for (int px = px0; px <= px1; ++px) {
            const double whole = whole_weights_[std::size_t((py - cy + margin_) * span + (px - cx + margin_))];
            if (whole != 0.0) f(px, py, whole, std::size_t(py - tile.ymin) * w + (px - tile.xmin));
        }
}

void ScanlinePlan::shade_into(const Face& face, SampleValue& v, ScanScratch& sc) const {
    // Front to back at the face's centroid: the order is the same anywhere on it.
    v.colour = {};
    v.transmittance = 1.0;
    v.held = 0.0;
    v.shares.clear();
    const Point2 at = face.polygon.centroid();
    sc.front_to_back.assign(face.cover.begin(), face.cover.end());
    std::sort(sc.front_to_back.begin(), sc.front_to_back.end(),
              [&](const ScreenPolygon* a, const ScreenPolygon* b) { return in_front(*a, *b, at); });
    for (const ScreenPolygon* q : sc.front_to_back) {
        const ScreenPolygon& p = *q;
        const double fraction = p.opacity * v.transmittance;
        if (fraction > 0.0 && p.holdout) {
            v.held += fraction;
        } else if (fraction > 0.0) {
            v.colour += p.colour() * fraction;
            v.shares.push_back({p.object(), fraction});
        }
        v.transmittance = p.opacity >= 1.0 ? 0.0 : v.transmittance * (1.0 - p.opacity);
        if (v.transmittance == 0.0) break;
    }
    v.alpha = 1.0 - v.transmittance - v.held;
}

std::shared_ptr<ScanlinePlan> make_scanline_plan(const Job& job, int threads) {
    return std::make_shared<ScanlinePlan>(job, threads);
}

void render_scanline_tile(Job& job, std::size_t tile_index, Scratch& s) { job.plan->render_tile(job, tile_index, s); }

void scanline_stats(const ScanlinePlan& plan, RenderStats& stats) {
    stats.instants = plan.instant_count();
    stats.polygons = plan.polygon_count();
}

}  // namespace cryptomatte::render::detail
