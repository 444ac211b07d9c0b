// Ray queries over the scene: every surface a ray crosses, front to back, up to the first
// opaque one, through a BVH over the objects' bounds across the shutter.
#pragma once

#include <cryptomatte/render/bvh.h>
#include <cryptomatte/render/scene.h>

#include <cstdint>
#include <vector>

namespace cryptomatte::render {

struct Hit {
    double t = 0.0;
    std::uint32_t object = 0;
    Vec3 normal;  // world space, not normalised
};

class Tracer {
public:
    explicit Tracer(const Scene& scene);

    // Sorted by t (ties by object index), ending at the first opaque hit. `hits` is reused
    // so that tracing does not allocate.
    void trace(const Ray& ray, std::vector<Hit>& hits) const;

private:
    struct Placed {
        const Shape* shape = nullptr;
        const Motion* motion = nullptr;  // null when the object does not move
        Affine to_object;                // when it does not
        bool opaque = true;
    };
    std::vector<Placed> placed_;
    Bvh bvh_;
};

}  // namespace cryptomatte::render
