#include <cryptomatte/render/camera.h>
#include <cryptomatte/render/tessellate.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

namespace cryptomatte::render {

namespace {

constexpr double kPi = std::numbers::pi;

// The largest angular step whose chordal error r·(1 − cos step) stays within the bound.
double angular_step(double radius_pixels, double chordal_error_pixels) {
    if (radius_pixels <= chordal_error_pixels) return kPi / 2;
    return std::acos(1.0 - chordal_error_pixels / radius_pixels);
}

int steps_for(double angle, double step, int least) {
    const double n = std::ceil(angle / step);
    return std::clamp(n > double(kMaxSegments) ? kMaxSegments : int(n), least, kMaxSegments);
}

double largest_scale(const Motion& motion) {
    double s = 0.0;
    for (const Pose* pose : {&motion.open, &motion.close})
        for (int axis = 0; axis < 3; ++axis) s = std::max(s, std::abs(pose->scale[axis]));
    return s;
}

}  // namespace

SphereTessellation sphere_tessellation(double radius_pixels, double chordal_error_pixels) {
    // A grid cell's corners lie on a circle about its centre of angular radius at most half its
    // diagonal, step · √2 / √2 at the equator and less towards the poles; its two triangles lie in
    // that circle's plane, at most r·(1 − cos step) inside the sphere.
    const double step = std::sqrt(2.0) * angular_step(radius_pixels, chordal_error_pixels);
    return {steps_for(2 * kPi, step, 8), steps_for(kPi, step, 4)};
}

int disc_segments(double radius_pixels, double chordal_error_pixels) {
    // A chord spanning 2·step strays r·(1 − cos step) from the circle.
    return steps_for(2 * kPi, 2.0 * angular_step(radius_pixels, chordal_error_pixels), 8);
}

double sphere_chordal_error(const SphereTessellation& t) {
    return 1.0 - std::cos(std::max(2 * kPi / t.segments, kPi / t.rings) / std::sqrt(2.0));
}

double disc_chordal_error(int segments) { return 1.0 - std::cos(kPi / segments); }

std::shared_ptr<const Mesh> sphere_mesh(double radius, const SphereTessellation& t, bool with_bvh) {
    auto mesh = std::make_shared<Mesh>();
    const auto at = [&](int ring, int segment) {
        const double theta = kPi * ring / t.rings;
        const double phi = 2 * kPi * segment / t.segments;
        return Vec3{radius * std::sin(theta) * std::cos(phi), radius * std::sin(theta) * std::sin(phi),
                    radius * std::cos(theta)};
    };
    mesh->vertices.push_back({0.0, 0.0, radius});  // north pole
    for (int ring = 1; ring < t.rings; ++ring)
        for (int segment = 0; segment < t.segments; ++segment) mesh->vertices.push_back(at(ring, segment));
    mesh->vertices.push_back({0.0, 0.0, -radius});  // south pole
    const auto index = [&](int ring, int segment) {
        if (ring == 0) return std::uint32_t(0);
        if (ring == t.rings) return std::uint32_t(mesh->vertices.size() - 1);
        return std::uint32_t(1 + (ring - 1) * t.segments + segment % t.segments);
    };
    const auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        const Vec3& p = mesh->vertices[a];
        const Vec3 n = cross(mesh->vertices[b] - p, mesh->vertices[c] - p);
        // Outward: the normal points away from the centre.
        if (dot(n, p + mesh->vertices[b] + mesh->vertices[c]) < 0.0) std::swap(b, c);
        mesh->triangles.push_back({a, b, c});
    };
    // The grid's cells between the caps first, each a planar quad a, b, d, c (its corners lie on
    // two circles of latitude, symmetric about a meridian plane) split along b–c; then the caps'
    // triangles.
    for (int ring = 1; ring + 1 < t.rings; ++ring)
        for (int segment = 0; segment < t.segments; ++segment) {
            const std::uint32_t a = index(ring, segment), b = index(ring, segment + 1);
            const std::uint32_t c = index(ring + 1, segment), d = index(ring + 1, segment + 1);
            std::array<std::uint32_t, 4> quad{a, b, d, c};
            const Vec3 n = cross(mesh->vertices[b] - mesh->vertices[a], mesh->vertices[c] - mesh->vertices[a]);
            if (dot(n, mesh->vertices[a] + mesh->vertices[b] + mesh->vertices[c]) < 0.0) quad = {a, c, d, b};
            mesh->quads.push_back(quad);
            add(a, b, c);
            add(b, d, c);
        }
    for (int segment = 0; segment < t.segments; ++segment) {
        add(index(0, segment), index(1, segment + 1), index(1, segment));
        add(index(t.rings - 1, segment), index(t.rings - 1, segment + 1), index(t.rings, segment));
    }
    mesh->closed = true;
    mesh->reach = radius;
    if (with_bvh) mesh->build_bvh();
    return mesh;
}

std::shared_ptr<const Mesh> disc_mesh(double radius, int segments, bool with_bvh) {
    auto mesh = std::make_shared<Mesh>();
    mesh->vertices.push_back({0.0, 0.0, 0.0});
    for (int i = 0; i < segments; ++i) {
        const double phi = 2 * kPi * i / segments;
        mesh->vertices.push_back({radius * std::cos(phi), radius * std::sin(phi), 0.0});
    }
    for (int i = 0; i < segments; ++i)
        mesh->triangles.push_back({0, std::uint32_t(1 + i), std::uint32_t(1 + (i + 1) % segments)});
    if (with_bvh) mesh->build_bvh();
    return mesh;
}

double radius_in_pixels(const Scene& scene, const Object& object, double radius) {
    const CameraRays camera(scene.camera);
    // The sphere about the object's origin that holds it over the whole shutter: spheres and
    // discs lie within `radius` of their origin under any rotation.
    const double reach = radius * largest_scale(object.motion);
    const Vec3 centre = (object.motion.open.translate + object.motion.close.translate) * 0.5;
    const double bound = reach + 0.5 * length(object.motion.close.translate - object.motion.open.translate);
    const Vec3 d = centre - camera.position();
    const double distance = length(d);
    // Off the axis a metre spans more pixels, by 1 + tan² of the angle (1 / cos²): at most at
    // the sphere's edge nearest the image's corner, and never more than at the image's corner,
    // where the visible part of anything off screen lies.
    const double tx = camera.tan_half_fov(), ty = tx * scene.camera.height / scene.camera.width;
    const double corner = std::atan(std::sqrt(tx * tx + ty * ty));
    double angle = corner;
    if (distance > bound) {
        const double off_axis = std::acos(std::clamp(dot(d, camera.forward()) / distance, -1.0, 1.0));
        angle = std::min(corner, off_axis + std::asin(bound / distance));
    }
    // Nearer than a millimetre, the segment cap decides anyway.
    const double nearest = std::max(distance - bound, 1e-3);
    const double cos_angle = std::cos(angle);
    return reach * camera.pixels_per_unit(nearest) / (cos_angle * cos_angle);
}

Scene tessellated(const Scene& scene, bool with_bvh) {
    Scene out = scene;
    const double error = scene.render.chordal_error;
    // Scattered objects share a radius and often a tessellation: one mesh each.
    std::map<std::tuple<int, double, int, int>, std::shared_ptr<const Mesh>> made;
    for (Object& object : out.objects) {
        if (const auto* sphere = std::get_if<Sphere>(&object.shape)) {
            const SphereTessellation t = sphere_tessellation(radius_in_pixels(scene, object, sphere->radius), error);
            auto& mesh = made[{0, sphere->radius, t.segments, t.rings}];
            if (!mesh) mesh = sphere_mesh(sphere->radius, t, with_bvh);
            object.shape = mesh;
        } else if (const auto* disc = std::get_if<Disc>(&object.shape)) {
            const int n = disc_segments(radius_in_pixels(scene, object, disc->radius), error);
            auto& mesh = made[{1, disc->radius, n, 0}];
            if (!mesh) mesh = disc_mesh(disc->radius, n, with_bvh);
            object.shape = mesh;
        }
    }
    return out;
}

double max_chordal_error(const Scene& scene) {
    double worst = 0.0;
    const double error = scene.render.chordal_error;
    for (const Object& object : scene.objects) {
        if (const auto* sphere = std::get_if<Sphere>(&object.shape)) {
            const double r = radius_in_pixels(scene, object, sphere->radius);
            worst = std::max(worst, r * sphere_chordal_error(sphere_tessellation(r, error)));
        } else if (const auto* disc = std::get_if<Disc>(&object.shape)) {
            const double r = radius_in_pixels(scene, object, disc->radius);
            worst = std::max(worst, r * disc_chordal_error(disc_segments(r, error)));
        }
    }
    return worst;
}

}  // namespace cryptomatte::render
