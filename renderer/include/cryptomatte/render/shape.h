// The primitives, in object space: spheres about the origin, quads and discs in the z = 0
// plane facing +z, and triangle meshes.
#pragma once

#include <cryptomatte/render/bvh.h>
#include <cryptomatte/render/math.h>

#include <array>
#include <cstdint>
#include <memory>
#include <variant>
#include <vector>

namespace cryptomatte::render {

struct Sphere {
    double radius = 1.0;
};

// x in [-width/2, width/2], y in [-height/2, height/2].
struct Quad {
    double width = 1.0;
    double height = 1.0;
};

struct Disc {
    double radius = 1.0;
};

struct Mesh {
    std::vector<Vec3> vertices;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    Bvh bvh;  // over the triangles; build_bvh() makes it
    // Closed, with every triangle wound outward (a tessellated sphere): when opaque, the
    // scanline method leaves out the triangles facing away, which the others always hide.
    bool closed = false;
    double reach = 0.0;  // when closed: the farthest corner from the object's origin
    // Planar convex quads that the first 2 · quads.size() triangles pair into, two each, for
    // renderers of polygons (a sphere's grid cells): half the polygons for the same surface.
    std::vector<std::array<std::uint32_t, 4>> quads;

    void build_bvh();
};

using Shape = std::variant<Sphere, Quad, Disc, std::shared_ptr<const Mesh>>;

Bounds3 object_bounds(const Shape& shape);

// One crossing of a ray with a surface: the ray parameter and the object-space normal (not
// normalised; either side).
struct SurfaceHit {
    double t = 0.0;
    Vec3 normal;
};

// Every crossing with t in (0, t_max], in no particular order. A sphere can give two: both
// its faces are seen through transparency.
template <typename OnHit>
void intersect(const Shape& shape, const Ray& ray, double t_max, OnHit&& on_hit);

// Möller–Trumbore, with the edges inclusive so that no ray slips between two triangles.
inline bool intersect_triangle(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Ray& ray,
                               double t_max, SurfaceHit& hit) {
    const Vec3 e1 = p1 - p0;
    const Vec3 e2 = p2 - p0;
    const Vec3 p = cross(ray.direction, e2);
    const double det = dot(e1, p);
    if (det == 0.0) return false;
    const double inv = 1.0 / det;
    const Vec3 s = ray.origin - p0;
    const double u = dot(s, p) * inv;
    if (u < 0.0 || u > 1.0) return false;
    const Vec3 q = cross(s, e1);
    const double v = dot(ray.direction, q) * inv;
    if (v < 0.0 || u + v > 1.0) return false;
    const double t = dot(e2, q) * inv;
    if (!(t > 0.0 && t <= t_max)) return false;
    hit = {t, cross(e1, e2)};
    return true;
}

template <typename OnHit>
void intersect(const Shape& shape, const Ray& ray, double t_max, OnHit&& on_hit) {
    const Vec3& o = ray.origin;
    const Vec3& d = ray.direction;
    if (const auto* sphere = std::get_if<Sphere>(&shape)) {
        // |o + t d|² = r², solved in the cancellation-free form.
        const double a = dot(d, d);
        const double b = dot(o, d);
        const double c = dot(o, o) - sphere->radius * sphere->radius;
        const double discriminant = b * b - a * c;
        if (discriminant < 0.0) return;
        const double root = std::sqrt(discriminant);
        const double q = b < 0.0 ? -b + root : -b - root;
        if (q == 0.0) return;
        double t0 = q / a;
        double t1 = c / q;
        if (t0 > t1) std::swap(t0, t1);
        for (double t : {t0, t1})
            if (t > 0.0 && t <= t_max) on_hit(SurfaceHit{t, o + d * t});
        return;
    }
    if (std::holds_alternative<Quad>(shape) || std::holds_alternative<Disc>(shape)) {
        if (d.z == 0.0) return;
        const double t = -o.z / d.z;
        if (!(t > 0.0 && t <= t_max)) return;
        const double x = o.x + d.x * t;
        const double y = o.y + d.y * t;
        if (const auto* quad = std::get_if<Quad>(&shape)) {
            if (std::abs(x) > 0.5 * quad->width || std::abs(y) > 0.5 * quad->height) return;
        } else {
            const double r = std::get<Disc>(shape).radius;
            if (x * x + y * y > r * r) return;
        }
        on_hit(SurfaceHit{t, Vec3{0.0, 0.0, 1.0}});
        return;
    }
    const Mesh& mesh = *std::get<std::shared_ptr<const Mesh>>(shape);
    double limit = t_max;
    mesh.bvh.traverse(ray, limit, [&](std::uint32_t triangle) {
        const auto& tri = mesh.triangles[triangle];
        SurfaceHit hit;
        if (intersect_triangle(mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]],
                               ray, t_max, hit))
            on_hit(hit);
    });
}

}  // namespace cryptomatte::render
