// The manifest as the viewer's tree browses it: core's ManifestTree over a type's manifest, with
// the names folded once for search, and per frame each node's figures (what the frame shows of
// its subtree). Qt-free, immutable once built, and built off the UI thread (OutlineBuilder), so
// a million names never stall the window.
#pragma once

#include <cryptomatte/coverage_stats.h>
#include <cryptomatte/manifest.h>
#include <cryptomatte/manifest_tree.h>

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace cryptomatte::viewer {

class ManifestOutline {
public:
    // Throws Error for separators that are not ASCII (check_tree_separators).
    ManifestOutline(std::shared_ptr<const Manifest> manifest, std::string_view separators);
    ManifestOutline(const ManifestOutline&) = delete;
    ManifestOutline& operator=(const ManifestOutline&) = delete;

    const std::shared_ptr<const Manifest>& manifest() const noexcept { return manifest_; }
    const ManifestTree& tree() const noexcept { return tree_; }
    const std::string& separators() const noexcept { return tree_.separators(); }
    // Names that share an ID (their mattes cannot be told apart), and the other names of each.
    const std::vector<Collision>& collisions() const noexcept { return collisions_; }
    // The names that share `id` with another, or null.
    const Collision* collision(Id id) const;

    // What a search keeps: per node, whether its path is a name holding `text` (ASCII letters
    // in either case, other bytes as they are) or the parent of one. The root is always kept;
    // an empty text keeps everything. `matches` counts the names found.
    std::vector<std::uint8_t> search(std::string_view text, std::size_t* matches = nullptr) const;

    // Bytes held beyond the manifest: the tree and the search text.
    std::size_t memory_bytes() const noexcept;

private:
    std::shared_ptr<const Manifest> manifest_;
    ManifestTree tree_;
    std::vector<Collision> collisions_;
    std::unordered_map<Id, std::size_t> collided_;  // ID -> index in collisions_
    std::string folded_;                 // every name node's path, lower-cased ASCII, one after another
    std::vector<std::uint64_t> starts_;  // where each name node's path starts in folded_; one more at the end
    std::vector<TreeIndex> name_nodes_;  // the name node of each path in folded_
};

// Whether two manifests hold the same names with the same IDs, in the same order: a sequence's
// frames each parse their own manifest, mostly of the same names, and those keep their tree.
bool same_names(const Manifest& a, const Manifest& b);

// A frame's figures per node of an outline: IdFigures summed over each subtree
// (ManifestTree::subtree_figures), from one pass over the frame's ranks.
struct OutlineFigures {
    std::shared_ptr<const ManifestOutline> outline;
    TreeFigures nodes;  // by node index
    std::size_t visible_names = 0;  // names some pixel holds
};

OutlineFigures outline_figures(std::shared_ptr<const ManifestOutline> outline, const RankImage& ranks,
                               int threads = 0);

}  // namespace cryptomatte::viewer
