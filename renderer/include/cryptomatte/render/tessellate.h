// Spheres and discs as triangle meshes, for the scanline method, which renders polygons
// exactly: the tessellation is part of the scene it renders. Each object gets as many
// segments as keep its chordal error (the most a triangle strays from the true surface) within
// RenderSettings::chordal_error pixels at the object's nearest distance from the camera, over
// the whole shutter, anywhere in the image.
#pragma once

#include <cryptomatte/render/scene.h>

#include <memory>

namespace cryptomatte::render {

// More than this many segments around (a sphere or disc filling the view from nearby) would
// cost more than it shows; the stats then report the larger error reached.
inline constexpr int kMaxSegments = 1024;

struct SphereTessellation {
    int segments = 8;  // around the axis (longitude)
    int rings = 4;     // pole to pole (latitude)
};

// Every triangle's corners lie on the sphere, and the angular grid steps are at most √2 · step
// radians, so no point of a triangle is further than radius · (1 − cos step) inside it.
SphereTessellation sphere_tessellation(double radius_pixels, double chordal_error_pixels);
int disc_segments(double radius_pixels, double chordal_error_pixels);

// Closed, wound outward; vertices on the sphere of `radius` about the origin. `with_bvh`
// builds the triangles' BVH, which only the ray caster needs.
std::shared_ptr<const Mesh> sphere_mesh(double radius, const SphereTessellation& t, bool with_bvh = true);
// A fan about the centre in the z = 0 plane, corners on the circle.
std::shared_ptr<const Mesh> disc_mesh(double radius, int segments, bool with_bvh = true);

// The chordal error bound a tessellation reaches, as a fraction of the radius.
double sphere_chordal_error(const SphereTessellation& t);
double disc_chordal_error(int segments);

// The radius in pixels that an object's radius reaches at its nearest over the shutter.
double radius_in_pixels(const Scene& scene, const Object& object, double radius);

// `scene` with every sphere and disc a mesh; quads and meshes stay as they are. Objects keep
// their order, names and materials. The ray caster can render the result (`with_bvh`), to
// check the scanline method on the very same polygons.
Scene tessellated(const Scene& scene, bool with_bvh = true);
// The largest chordal error, in pixels, of any sphere or disc of `scene` once tessellated.
double max_chordal_error(const Scene& scene);

}  // namespace cryptomatte::render
