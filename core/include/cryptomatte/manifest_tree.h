// A manifest's names as a tree by namespace: `/set/room/chair01/leg2`, `chair01:seat` and
// `/obj/instance1:instances:12` split at separators ('/' and ':' by default), for hosts that
// browse large manifests (the viewer, `names --tree`, Python's Type.tree), with the frame's
// figures summed per node, the matte-list entries that select a node's subtree, and what selecting
// a node does to a matte list.
#pragma once

#include <cryptomatte/coverage_stats.h>
#include <cryptomatte/id.h>
#include <cryptomatte/manifest.h>
#include <cryptomatte/matte_list.h>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

using TreeIndex = std::uint32_t;

// A name is split into at most this many levels; the rest of it stays in the last level's label,
// so every walk over a tree (printing it, nesting it as JSON or Python) is bounded however many
// separators a hostile manifest's name holds.
inline constexpr std::size_t kMaxTreeDepth = 256;

struct TreeNode {
    // The name prefix the node stands for, up to a separator or the end: "/set/room". The
    // root's is empty. Views into the manifest's names, which must outlive the tree.
    std::string_view path;
    // Where this level's text starts in `path`: its separator, then its text ("/room",
    // ":seat"); a first level that starts with no separator is its text alone ("chair01"). An
    // empty segment (`a//b`, a trailing ':') is its separator alone.
    std::size_t label_start = 0;
    // A node whose path is itself a name (`/a` beside `/a/b`) is one node, a leaf too.
    bool is_name = false;
    Id id = 0;  // the name's ID, when is_name
    TreeIndex parent = 0;
    TreeIndex first_child = 0;  // where its children start in ManifestTree::children
    TreeIndex child_count = 0;
    std::size_t names = 0;  // names in its subtree, itself included

    std::string_view label() const noexcept { return path.substr(label_start); }
};

// A frame's figures per node of a tree: held only for the nodes whose subtree some pixel holds,
// so a manifest of a million names of which a frame shows 300 costs a few hundred entries.
class TreeFigures {
public:
    TreeFigures() = default;
    explicit TreeFigures(std::vector<std::pair<TreeIndex, IdFigures>> by_node);  // sorted by node

    // The node's figures; zeros (an empty box) for a node no pixel of the frame holds.
    const IdFigures& operator[](TreeIndex node) const noexcept;
    // The same, or null for a node no pixel holds.
    const IdFigures* find(TreeIndex node) const noexcept;
    // The nodes with figures, by node index.
    const std::vector<std::pair<TreeIndex, IdFigures>>& entries() const noexcept { return by_node_; }

private:
    std::vector<std::pair<TreeIndex, IdFigures>> by_node_;
};

// Throws Error unless every separator is ASCII (a byte of a UTF-8 character would split the
// character): what ManifestTree takes, for hosts that check an option before any work.
void check_tree_separators(std::string_view separators);

class ManifestTree {
public:
    // Splits every name of `manifest` before each byte of `separators` (ASCII; empty: a flat
    // list). Throws Error for a separator that is not ASCII: a byte of a UTF-8 character would
    // split the character.
    explicit ManifestTree(const Manifest& manifest, std::string_view separators = "/:");
    // The nodes are views into the manifest's names: never of a temporary.
    explicit ManifestTree(Manifest&& manifest, std::string_view separators = "/:") = delete;

    const Manifest& manifest() const noexcept { return *manifest_; }
    const std::vector<TreeNode>& nodes() const noexcept { return nodes_; }
    const TreeNode& root() const noexcept { return nodes_.front(); }
    const std::string& separators() const noexcept { return separators_; }
    // A node's children, in byte order of their labels.
    std::span<const TreeIndex> children(TreeIndex node) const noexcept {
        return {children_.data() + nodes_[node].first_child, nodes_[node].child_count};
    }

    // The node of a name or prefix (`/set/room`), or nothing. An empty path is the root (an
    // empty name, which a manifest may hold, is a leaf under the root with an empty label).
    std::optional<TreeIndex> find(std::string_view path) const;
    // The node of a name of the manifest (the empty name too), or nothing for a prefix or an
    // unknown name.
    std::optional<TreeIndex> find_name(std::string_view name) const;

    // The entries that select exactly the node's subtree, whatever the names hold: one pattern
    // per separator its children start with (`/set/room/*`, `chair01:*`, escaped), and the name
    // itself when the node is a name. Empty for the root.
    std::vector<MatteEntry> subtree_entries(TreeIndex node) const;
    // The IDs of the names in the node's subtree.
    IdSet subtree_ids(TreeIndex node) const;
    // Whether `node` is `ancestor` or lies below it.
    bool in_subtree(TreeIndex node, TreeIndex ancestor) const noexcept;

    // Per node, the frame's figures summed over its subtree: `pixels` and `top_pixels` add the
    // names' own (a pixel two names share counts twice), `area` their coverage; `box` joins them.
    // Names share figures when they share an ID. Costs the IDs the frame holds, not the names.
    TreeFigures subtree_figures(const CoverageStats& stats) const;

private:
    const Manifest* manifest_;
    std::string separators_;
    std::vector<TreeNode> nodes_;
    std::vector<TreeIndex> children_;  // every node's children, one run per node
};

// Selecting a node as a host's tree does (a click; an exclusion with Ctrl, as a pick): afterwards
// `list` selects what it did plus (`selected`) or minus exactly the node's subtree, and stays
// short: the entries whose every match lies inside the subtree give way to the subtree's own
// entries (`/set/room/*`; none when a pattern above it selects it already; an exclusion
// `-/set/room/*` only when something outside still selects part of it), so the list follows the
// hierarchy over a sequence. A list of only exclusions (every name but those) stays one. The
// result is checked against the selection it must make, as resolve reads lists. Throws Error, leaving `list` unchanged, when adding is undone by an
// exclusion outside the subtree (`-/set/*` while adding `/set/room`), naming that exclusion; and
// for the root, which no entry of its own selects.
void select_subtree(MatteList& list, const ManifestTree& tree, TreeIndex node, bool selected);

}  // namespace cryptomatte
