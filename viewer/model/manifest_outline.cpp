#include "model/manifest_outline.h"

#include <cstring>

namespace cryptomatte::viewer {

namespace {

char fold(char c) noexcept { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

}  // namespace

ManifestOutline::ManifestOutline(std::shared_ptr<const Manifest> manifest, std::string_view separators)
    : manifest_(std::move(manifest)), tree_(*manifest_, separators) {
    const std::vector<TreeNode>& nodes = tree_.nodes();
    std::size_t bytes = 0, names = 0;
    for (const TreeNode& node : nodes)
        if (node.is_name) bytes += node.path.size(), ++names;
    folded_.reserve(bytes);
    starts_.reserve(names + 1);
    name_nodes_.reserve(names);
    for (TreeIndex i = 0; i < nodes.size(); ++i) {
        if (!nodes[i].is_name) continue;
        starts_.push_back(folded_.size());
        name_nodes_.push_back(i);
        for (const char c : nodes[i].path) folded_.push_back(fold(c));
    }
    starts_.push_back(folded_.size());
    collisions_ = manifest_->collisions();
    for (std::size_t i = 0; i < collisions_.size(); ++i) collided_.emplace(collisions_[i].id, i);
}

const Collision* ManifestOutline::collision(Id id) const {
    const auto it = collided_.find(id);
    return it == collided_.end() ? nullptr : &collisions_[it->second];
}

std::vector<std::uint8_t> ManifestOutline::search(std::string_view text, std::size_t* matches) const {
    const std::vector<TreeNode>& nodes = tree_.nodes();
    std::vector<std::uint8_t> keep(nodes.size(), text.empty() ? 1 : 0);
    keep[0] = 1;
    std::size_t found = 0;
    if (!text.empty()) {
        std::string needle(text);
        for (char& c : needle) c = fold(c);
        // One search over every name at once; a hit that runs into the next name is no hit.
        const char* const begin = folded_.data();
        std::size_t from = 0;
        std::size_t name = 0;
        while (from + needle.size() <= folded_.size()) {
            const void* hit = memmem(begin + from, folded_.size() - from, needle.data(), needle.size());
            if (!hit) break;
            const auto at = static_cast<std::size_t>(static_cast<const char*>(hit) - begin);
            // The name holding the hit: names are in order, so the walk only moves forward.
            while (starts_[name + 1] <= at) ++name;
            if (at + needle.size() > starts_[name + 1]) {
                from = at + 1;
                continue;
            }
            ++found;
            for (TreeIndex n = name_nodes_[name]; !keep[n]; n = nodes[n].parent) keep[n] = 1;
            from = starts_[name + 1];  // the next name
        }
    } else {
        found = name_nodes_.size();
    }
    if (matches) *matches = found;
    return keep;
}

std::size_t ManifestOutline::memory_bytes() const noexcept {
    // Nodes in use: what the tree reserved beyond them is never touched, so never resident.
    return tree_.nodes().size() * sizeof(TreeNode) + tree_.nodes().size() * sizeof(TreeIndex) + folded_.size() +
           starts_.size() * sizeof(std::uint64_t) + name_nodes_.size() * sizeof(TreeIndex);
}

bool same_names(const Manifest& a, const Manifest& b) {
    if (&a == &b) return true;
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a.entries()[i].id != b.entries()[i].id || a.entries()[i].name != b.entries()[i].name) return false;
    return true;
}

OutlineFigures outline_figures(std::shared_ptr<const ManifestOutline> outline, const RankImage& ranks, int threads) {
    OutlineFigures figures;
    const CoverageStats stats = coverage_stats(ranks, std::nullopt, threads);
    figures.nodes = outline->tree().subtree_figures(stats);
    for (const auto& [node, f] : figures.nodes.entries())
        if (outline->tree().nodes()[node].is_name) ++figures.visible_names;
    figures.outline = std::move(outline);
    return figures;
}

}  // namespace cryptomatte::viewer
