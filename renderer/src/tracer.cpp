#include <cryptomatte/render/tracer.h>

#include <algorithm>

namespace cryptomatte::render {

Tracer::Tracer(const Scene& scene) {
    std::vector<Bounds3> bounds;
    bounds.reserve(scene.objects.size());
    placed_.reserve(scene.objects.size());
    for (const Object& object : scene.objects) {
        Placed p;
        p.shape = &object.shape;
        p.opaque = scene.materials[object.material].opacity >= 1.0;
        if (object.motion.moving())
            p.motion = &object.motion;
        else
            p.to_object = world_to_object(object.motion.open);
        placed_.push_back(p);
        bounds.push_back(motion_bounds(object.motion, object_bounds(object.shape)));
    }
    bvh_ = Bvh(bounds);
}

void Tracer::trace(const Ray& ray, std::vector<Hit>& hits) const {
    hits.clear();
    double t_max = Bounds3::kInf;
    bvh_.traverse(ray, t_max, [&](std::uint32_t index) {
        const Placed& p = placed_[index];
        const Affine to_object = p.motion ? world_to_object(p.motion->at(ray.time)) : p.to_object;
        const Ray local{to_object.point(ray.origin), to_object.vector(ray.direction), ray.time};
        intersect(*p.shape, local, t_max, [&](const SurfaceHit& h) {
            hits.push_back({h.t, index, to_object.transposed_vector(h.normal)});
            if (p.opaque && h.t < t_max) t_max = h.t;
        });
    });
    std::erase_if(hits, [&](const Hit& h) { return h.t > t_max; });
    std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) {
        return a.t < b.t || (a.t == b.t && a.object < b.object);
    });
}

}  // namespace cryptomatte::render
