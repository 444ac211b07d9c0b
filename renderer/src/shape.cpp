#include <cryptomatte/render/shape.h>

namespace cryptomatte::render {

void Mesh::build_bvh() {
    std::vector<Bounds3> boxes;
    boxes.reserve(triangles.size());
    for (const auto& tri : triangles) {
        Bounds3 box;
        for (std::uint32_t v : tri) box.extend(vertices[v]);
        boxes.push_back(box);
    }
    bvh = Bvh(boxes);
}

Bounds3 object_bounds(const Shape& shape) {
    Bounds3 box;
    if (const auto* sphere = std::get_if<Sphere>(&shape)) {
        const double r = sphere->radius;
        box.extend(Vec3{-r, -r, -r});
        box.extend(Vec3{r, r, r});
    } else if (const auto* quad = std::get_if<Quad>(&shape)) {
        box.extend(Vec3{-0.5 * quad->width, -0.5 * quad->height, 0.0});
        box.extend(Vec3{0.5 * quad->width, 0.5 * quad->height, 0.0});
    } else if (const auto* disc = std::get_if<Disc>(&shape)) {
        box.extend(Vec3{-disc->radius, -disc->radius, 0.0});
        box.extend(Vec3{disc->radius, disc->radius, 0.0});
    } else {
        box = std::get<std::shared_ptr<const Mesh>>(shape)->bvh.bounds();
    }
    return box;
}

}  // namespace cryptomatte::render
