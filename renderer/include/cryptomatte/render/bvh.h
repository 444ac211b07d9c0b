// A bounding volume hierarchy over boxes: the scene's objects in world space, and each
// mesh's triangles in object space. Built by median split, so the build is deterministic.
#pragma once

#include <cryptomatte/render/math.h>

#include <cstdint>
#include <vector>

namespace cryptomatte::render {

class Bvh {
public:
    Bvh() = default;
    // Items are referred to by their index in `bounds`.
    explicit Bvh(const std::vector<Bounds3>& bounds);

    const Bounds3& bounds() const noexcept { return nodes_.empty() ? empty_ : nodes_.front().box; }
    std::size_t node_count() const noexcept { return nodes_.size(); }

    // Calls visit(item) for every item whose box the ray crosses within [0, t_max]. `visit`
    // may lower t_max (an opaque hit), which prunes the rest; near children go first.
    template <typename Visit>
    void traverse(const Ray& ray, double& t_max, Visit&& visit) const {
        if (nodes_.empty()) return;
        const Vec3 inverse{1.0 / ray.direction.x, 1.0 / ray.direction.y, 1.0 / ray.direction.z};
        const bool negative[3] = {inverse.x < 0, inverse.y < 0, inverse.z < 0};
        std::uint32_t stack[64];
        int top = 0;
        std::uint32_t node = 0;
        for (;;) {
            const Node& n = nodes_[node];
            if (n.box.hit(ray.origin, inverse, t_max)) {
                if (n.count > 0) {
                    for (std::uint32_t i = 0; i < n.count; ++i) visit(items_[n.first + i]);
                } else if (negative[n.axis]) {
                    stack[top++] = node + 1;
                    node = n.first;
                    continue;
                } else {
                    stack[top++] = n.first;
                    node = node + 1;
                    continue;
                }
            }
            if (top == 0) return;
            node = stack[--top];
        }
    }

private:
    // Interior: the left child follows the node, `first` is the right child, count 0.
    // Leaf: items_[first, first + count).
    struct Node {
        Bounds3 box;
        std::uint32_t first = 0;
        std::uint32_t count = 0;
        int axis = 0;
    };

    std::uint32_t build(const std::vector<Bounds3>& bounds, std::vector<Vec3>& centres,
                        std::uint32_t begin, std::uint32_t end, int depth);

    std::vector<Node> nodes_;
    std::vector<std::uint32_t> items_;
    Bounds3 empty_;
};

}  // namespace cryptomatte::render
