// Scenes whose coverage is known in closed form, for the renderer's tests: a camera on which
// one world unit is one pixel at a chosen depth, rectangles and triangles placed in raster
// units, and each pixel's full coverage read back in double precision.
#pragma once

#include <cryptomatte/id.h>
#include <cryptomatte/render/render.h>

#include <string>

namespace cryptomatte::render::analytic {

// A camera at the origin looking down -z with a 90° field of view: on the plane at depth
// width/2, one unit is one pixel, and film (fx, fy) is world (fx - width/2, height/2 - fy).
inline Scene flat_scene(int width, int height, int n, Filter filter) {
    Scene s;
    s.file = "analytic";
    s.camera.width = width;
    s.camera.height = height;
    s.camera.fov = 90.0;
    s.camera.position = {0, 0, 0};
    s.camera.look_at = {0, 0, -1};
    s.light.ambient = 1.0;  // flat colour: beauty is the material colour times coverage
    s.render.samples = n;
    s.render.filter = filter;
    s.render.types = {{"CryptoObject", NameRule::Object}};
    return s;
}

inline std::size_t add_material(Scene& s, const std::string& name, double opacity,
                         Vec3 colour = {1, 1, 1}) {
    s.materials.push_back(Material{name, colour, opacity});
    return s.materials.size() - 1;
}

// A quad that projects onto film [x0, x1] × [y0, y1] (raster units, y down), at `depth`.
inline void add_rect(Scene& s, const std::string& name, std::size_t material, double x0, double y0,
              double x1, double y1, double depth) {
    const double unit = depth / (0.5 * s.camera.width);  // world units per pixel at depth
    const double w = s.camera.width;
    const double h = s.camera.height;
    Object o;
    o.name = name;
    o.material = material;
    o.shape = Quad{(x1 - x0) * unit, (y1 - y0) * unit};
    const Pose pose{
        {(0.5 * (x0 + x1) - 0.5 * w) * unit, (0.5 * h - 0.5 * (y0 + y1)) * unit, -depth},
        {},
        {1, 1, 1}};
    o.motion = Motion{pose, pose};
    s.objects.push_back(o);
}

inline RenderResult render_full(const Scene& s, int threads = 2) {
    RenderOptions options;
    options.keep_full_coverage = true;
    return cryptomatte::render::render(s, options, threads);
}

// Coverage of `name` at (x, y) of type k, from the full ranking.
inline double coverage(const RenderResult& r, const std::string& name, int x, int y, std::size_t k = 0) {
    const Id id = name.empty() ? kBackgroundId : id_from_name(name);
    double sum = 0.0;
    for (const IdCoverage& e : r.full_coverage[k][r.beauty.index(x, y)])
        if (e.id == id) sum += e.coverage;
    return sum;
}

inline double total_coverage(const RenderResult& r, const std::string& name, std::size_t k = 0) {
    double sum = 0.0;
    const Box& w = r.beauty.window;
    for (int y = w.ymin; y <= w.ymax; ++y)
        for (int x = w.xmin; x <= w.xmax; ++x) sum += coverage(r, name, x, y, k);
    return sum;
}

}  // namespace cryptomatte::render::analytic
