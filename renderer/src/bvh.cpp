#include <cryptomatte/render/bvh.h>

#include <numeric>

namespace cryptomatte::render {

namespace {

constexpr std::uint32_t kLeafSize = 4;
// The traversal stack holds one entry per level; stop splitting well before it could overflow.
constexpr int kMaxDepth = 60;

}  // namespace

Bvh::Bvh(const std::vector<Bounds3>& bounds) {
    if (bounds.empty()) return;
    items_.resize(bounds.size());
    std::iota(items_.begin(), items_.end(), 0u);
    std::vector<Vec3> centres;
    centres.reserve(bounds.size());
    for (const Bounds3& b : bounds) centres.push_back(b.centre());
    nodes_.reserve(2 * bounds.size());
    build(bounds, centres, 0, static_cast<std::uint32_t>(bounds.size()), 0);
}

std::uint32_t Bvh::build(const std::vector<Bounds3>& bounds, std::vector<Vec3>& centres,
                         std::uint32_t begin, std::uint32_t end, int depth) {
    const std::uint32_t index = static_cast<std::uint32_t>(nodes_.size());
    nodes_.emplace_back();
    Bounds3 box;
    Bounds3 centre_box;
    for (std::uint32_t i = begin; i < end; ++i) {
        box.extend(bounds[items_[i]]);
        centre_box.extend(centres[items_[i]]);
    }
    nodes_[index].box = box;
    const int axis = centre_box.longest_axis();
    if (end - begin <= kLeafSize || depth >= kMaxDepth ||
        centre_box.hi[axis] == centre_box.lo[axis]) {
        nodes_[index].first = begin;
        nodes_[index].count = end - begin;
        return index;
    }
    const std::uint32_t middle = begin + (end - begin) / 2;
    // Ties broken by item index, so the tree never depends on the sort's whims.
    std::nth_element(items_.begin() + begin, items_.begin() + middle, items_.begin() + end,
                     [&](std::uint32_t a, std::uint32_t b) {
                         const double ca = centres[a][axis];
                         const double cb = centres[b][axis];
                         return ca < cb || (ca == cb && a < b);
                     });
    build(bounds, centres, begin, middle, depth + 1);
    const std::uint32_t right = build(bounds, centres, middle, end, depth + 1);
    nodes_[index].first = right;
    nodes_[index].axis = axis;
    return index;
}

}  // namespace cryptomatte::render
