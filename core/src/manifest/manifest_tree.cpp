#include <cryptomatte/manifest_tree.h>

#include "huge_pages.h"

#include <fmt/format.h>

#include <algorithm>
#include <functional>
#include <unordered_map>

namespace cryptomatte {

namespace {

// The nodes made so far, by (parent, label): open addressing over node indices, each slot
// holding the node's index and its hash's high half (0: empty), so a probe touches a node only
// when the hashes agree; only the label is hashed, so a name costs its length once however deep
// it is, and no node allocates.
class NodeTable {
public:
    explicit NodeTable(std::size_t expected) { zeroed(slots_, capacity_for(expected)); }

    // The index of the node (parent, label), or 0 when there is none yet; `slot` and `tag` are
    // where and how it goes in when made.
    template <typename Nodes>
    TreeIndex find(const Nodes& nodes, TreeIndex parent, std::string_view label, std::size_t& slot,
                   std::uint64_t& tag) const {
        const std::uint64_t h = hash(parent, label);
        tag = (h >> 32) | 1;  // never 0
        const std::size_t mask = slots_.size() - 1;
        for (slot = h & mask;; slot = (slot + 1) & mask) {
            const std::uint64_t entry = slots_[slot];
            if (entry == 0) return 0;
            const auto at = static_cast<TreeIndex>(entry);
            if ((entry >> 32) == tag && nodes[at].parent == parent && nodes[at].label() == label) return at;
        }
    }

    template <typename Nodes>
    void insert(const Nodes& nodes, std::size_t slot, std::uint64_t tag, TreeIndex node) {
        slots_[slot] = (tag << 32) | node;
        if (++used_ * 2 > slots_.size()) grow(nodes);
    }

private:
    static std::size_t capacity_for(std::size_t expected) {
        std::size_t capacity = 1024;
        while (capacity < expected * 2) capacity *= 2;
        return capacity;
    }
    static void zeroed(std::vector<std::uint64_t>& slots, std::size_t count) {
        detail::reserve_huge(slots, count);
        slots.assign(count, 0);
    }
    static std::uint64_t hash(TreeIndex parent, std::string_view label) noexcept {
        return std::hash<std::string_view>{}(label) ^ (static_cast<std::uint64_t>(parent) * 0x9E3779B97F4A7C15ull);
    }
    template <typename Nodes>
    void grow(const Nodes& nodes) {
        std::vector<std::uint64_t> old;
        zeroed(old, slots_.size() * 2);
        old.swap(slots_);
        const std::size_t mask = slots_.size() - 1;
        for (const std::uint64_t entry : old) {
            if (entry == 0) continue;
            const auto at = static_cast<TreeIndex>(entry);
            std::size_t slot = hash(nodes[at].parent, nodes[at].label()) & mask;
            while (slots_[slot] != 0) slot = (slot + 1) & mask;
            slots_[slot] = entry;
        }
    }

    std::vector<std::uint64_t> slots_;
    std::size_t used_ = 0;
};

}  // namespace

void check_tree_separators(std::string_view separators) {
    for (const char c : separators)
        if (static_cast<unsigned char>(c) >= 0x80)
            throw Error(fmt::format("the tree's separators '{}' must be ASCII: a byte of a UTF-8 character would "
                                    "split the character",
                                    separators));
}

ManifestTree::ManifestTree(const Manifest& manifest, std::string_view separators)
    : manifest_(&manifest), separators_(separators) {
    check_tree_separators(separators_);
    bool is_separator[256] = {};
    for (const char c : separators_) is_separator[static_cast<unsigned char>(c)] = true;

    // As many nodes as levels at most: counted first, so the array is never moved while it
    // grows (a million names make 120 MB of nodes, and every move faults its pages in again).
    // Capped for hostile names of thousands of levels; past that it grows as vectors do.
    std::size_t levels_upper = 1;
    for (const ManifestEntry& entry : manifest.entries()) {
        std::size_t levels = 1;
        for (std::size_t i = 1; i < entry.name.size() && levels < kMaxTreeDepth; ++i)
            levels += is_separator[static_cast<unsigned char>(entry.name[i])];
        levels_upper += levels;
    }
    const std::size_t expected = std::min(levels_upper, manifest.size() * 3 + 1);
    detail::reserve_huge(nodes_, expected);
    nodes_.push_back({});
    // Sized for the nodes a namespaced manifest makes (two or three a name); it grows past that.
    NodeTable made(expected);
    const auto node_for = [&](std::string_view path, TreeIndex parent) {
        const std::string_view label = path.substr(nodes_[parent].path.size());
        std::size_t slot = 0;
        std::uint64_t tag = 0;
        if (const TreeIndex found = made.find(nodes_, parent, label, slot, tag)) return found;
        const auto index = static_cast<TreeIndex>(nodes_.size());
        TreeNode node;
        node.path = path;
        node.label_start = nodes_[parent].path.size();
        node.parent = parent;
        nodes_.push_back(node);
        made.insert(nodes_, slot, tag, index);
        return index;
    };
    // The levels of the name before, (end, node): manifests list names of one namespace
    // together (often sorted), so the levels a name shares with the one before need no lookup.
    std::vector<std::pair<std::size_t, TreeIndex>> previous;
    std::string_view previous_name;
    for (const ManifestEntry& entry : manifest.entries()) {
        const std::string_view name = entry.name;
        const std::size_t limit = std::min(name.size(), previous_name.size());
        std::size_t common = 0;
        while (common < limit && name[common] == previous_name[common]) ++common;
        // A level that ends before the first byte that differs is the same node.
        std::size_t kept = 0;
        while (kept < previous.size() && previous[kept].first < common) ++kept;
        previous.resize(kept);
        TreeIndex at = kept ? previous.back().second : 0;
        // A level ends before each separator; a leading separator belongs to the first level.
        std::size_t levels = kept + 1;
        for (std::size_t i = kept ? previous.back().first + 1 : 1; i < name.size() && levels < kMaxTreeDepth; ++i)
            if (is_separator[static_cast<unsigned char>(name[i])]) {
                at = node_for(name.substr(0, i), at);
                previous.emplace_back(i, at);
                ++levels;
            }
        previous_name = name;
        at = node_for(name, at);
        nodes_[at].is_name = true;
        nodes_[at].id = entry.id;
    }
    // Parents come before their children, so one backward pass sums the subtrees.
    for (TreeNode& node : nodes_) node.names = node.is_name ? 1 : 0;
    for (std::size_t i = nodes_.size(); i-- > 1;) nodes_[nodes_[i].parent].names += nodes_[i].names;
    // Children as one array, a run per parent, each run in label order.
    for (std::size_t i = 1; i < nodes_.size(); ++i) ++nodes_[nodes_[i].parent].child_count;
    TreeIndex next = 0;
    for (TreeNode& node : nodes_) {
        node.first_child = next;
        next += node.child_count;
    }
    detail::reserve_huge(children_, next);
    children_.resize(next);
    std::vector<TreeIndex> filled;
    detail::reserve_huge(filled, nodes_.size());
    filled.assign(nodes_.size(), 0);
    for (std::size_t i = 1; i < nodes_.size(); ++i) {
        const TreeNode& parent = nodes_[nodes_[i].parent];
        children_[parent.first_child + filled[nodes_[i].parent]++] = static_cast<TreeIndex>(i);
    }
    const auto by_label = [this](TreeIndex a, TreeIndex b) { return nodes_[a].label() < nodes_[b].label(); };
    std::vector<std::pair<std::uint64_t, TreeIndex>> keyed;
    for (const TreeNode& node : nodes_) {
        const auto first = children_.begin() + node.first_child, last = first + node.child_count;
        // Children come in the order first seen, already sorted for a sorted manifest.
        if (node.child_count < 2 || std::is_sorted(first, last, by_label)) continue;
        if (node.child_count < 64) {
            std::sort(first, last, by_label);
            continue;
        }
        // Many children (`:asset_0` to `:asset_99999`): sorted by the 8 bytes after the start
        // they all share, held beside each index, so most comparisons read no label.
        const std::string_view head = nodes_[*first].label();
        std::size_t shared = head.size();
        for (auto it = first + 1; it != last && shared > 0; ++it) {
            const std::string_view l = nodes_[*it].label();
            std::size_t n = 0;
            while (n < shared && n < l.size() && l[n] == head[n]) ++n;
            shared = n;
        }
        keyed.clear();
        for (auto it = first; it != last; ++it) {
            const std::string_view l = nodes_[*it].label();
            std::uint64_t key = 0;
            for (std::size_t i = shared; i < shared + 8; ++i)
                key = (key << 8) | (i < l.size() ? static_cast<unsigned char>(l[i]) : 0u);
            keyed.emplace_back(key, *it);
        }
        std::sort(keyed.begin(), keyed.end(), [&](const auto& a, const auto& b) {
            if (a.first != b.first) return a.first < b.first;
            return nodes_[a.second].label().substr(shared) < nodes_[b.second].label().substr(shared);
        });
        for (std::size_t i = 0; i < keyed.size(); ++i) first[static_cast<std::ptrdiff_t>(i)] = keyed[i].second;
    }
}

std::optional<TreeIndex> ManifestTree::find(std::string_view path) const {
    if (path.empty()) return TreeIndex{0};
    TreeIndex at = 0;
    std::size_t start = 0;
    std::size_t levels = 1;
    for (std::size_t i = 1; i <= path.size(); ++i) {
        if (i < path.size() && (levels >= kMaxTreeDepth || separators_.find(path[i]) == std::string::npos)) continue;
        ++levels;
        const std::string_view label = path.substr(start, i - start);
        const std::span<const TreeIndex> children = this->children(at);
        const auto it = std::lower_bound(children.begin(), children.end(), label,
                                         [this](TreeIndex c, std::string_view l) { return nodes_[c].label() < l; });
        if (it == children.end() || nodes_[*it].label() != label) return std::nullopt;
        at = *it;
        start = i;
    }
    return at;
}

std::vector<MatteEntry> ManifestTree::subtree_entries(TreeIndex index) const {
    std::vector<MatteEntry> entries;
    if (index == 0 || index >= nodes_.size()) return entries;
    const TreeNode& node = nodes_[index];
    if (node.is_name) entries.push_back(MatteEntry::name(std::string(node.path)));
    // Every descendant's name starts with the path and then a separator: one pattern for each
    // separator the children start with, and nothing else matches it.
    std::string starts;
    for (const TreeIndex child : children(index)) {
        const char separator = nodes_[child].label().front();
        if (starts.find(separator) == std::string::npos) starts += separator;
    }
    std::sort(starts.begin(), starts.end());
    for (const char separator : starts)
        entries.push_back(MatteEntry::pattern(escape_wildcards(node.path) + escape_wildcards(std::string(1, separator)) +
                                              "*"));
    return entries;
}

IdSet ManifestTree::subtree_ids(TreeIndex index) const {
    IdSet ids;
    if (index >= nodes_.size()) return ids;
    ids.reserve(nodes_[index].names);
    std::vector<TreeIndex> stack{index};
    while (!stack.empty()) {
        const TreeIndex at = stack.back();
        stack.pop_back();
        if (nodes_[at].is_name) ids.insert(nodes_[at].id);
        for (const TreeIndex child : children(at)) stack.push_back(child);
    }
    return ids;
}

std::optional<TreeIndex> ManifestTree::find_name(std::string_view name) const {
    if (name.empty()) {
        // The empty name is a leaf under the root with an empty label: the first child, if any.
        const std::span<const TreeIndex> top = children(0);
        if (!top.empty() && nodes_[top.front()].label().empty() && nodes_[top.front()].is_name) return top.front();
        return std::nullopt;
    }
    const std::optional<TreeIndex> at = find(name);
    if (at && nodes_[*at].is_name) return at;
    return std::nullopt;
}

bool ManifestTree::in_subtree(TreeIndex node, TreeIndex ancestor) const noexcept {
    // Parents come before their children: the walk up stops once it passes the ancestor.
    while (node > ancestor) node = nodes_[node].parent;
    return node == ancestor;
}

TreeFigures::TreeFigures(std::vector<std::pair<TreeIndex, IdFigures>> by_node) : by_node_(std::move(by_node)) {}

const IdFigures* TreeFigures::find(TreeIndex node) const noexcept {
    const auto it = std::lower_bound(by_node_.begin(), by_node_.end(), node,
                                     [](const auto& entry, TreeIndex n) { return entry.first < n; });
    return it != by_node_.end() && it->first == node ? &it->second : nullptr;
}

const IdFigures& TreeFigures::operator[](TreeIndex node) const noexcept {
    static const IdFigures none;
    const IdFigures* f = find(node);
    return f ? *f : none;
}

TreeFigures ManifestTree::subtree_figures(const CoverageStats& stats) const {
    std::vector<std::pair<TreeIndex, IdFigures>> by_node;
    const auto add = [](IdFigures& sum, const IdFigures& f) {
        sum.pixels += f.pixels;
        sum.area += f.area;
        sum.top_pixels += f.top_pixels;
        sum.box = sum.box.united(f.box);
    };
    if (stats.ids.size() * 8 < nodes_.size()) {
        // Few IDs for many names: each ID's names, found through the manifest's index, and their
        // parents; a node's figures are added up as often as names below it are seen.
        std::unordered_map<TreeIndex, IdFigures> sums;
        for (const IdFigures& f : stats.ids)
            for (const std::string_view name : manifest_->names_for(f.id)) {
                const std::optional<TreeIndex> at = find_name(name);
                if (!at) continue;
                for (TreeIndex n = *at;; n = nodes_[n].parent) {
                    add(sums[n], f);
                    if (n == 0) break;
                }
            }
        by_node.reserve(sums.size());
        for (auto& [node, f] : sums) {
            f.id = nodes_[node].id;
            by_node.emplace_back(node, f);
        }
        std::sort(by_node.begin(), by_node.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        return TreeFigures(std::move(by_node));
    }
    // Many IDs: one pass over every node, parents after their children.
    std::vector<IdFigures> dense;
    detail::reserve_huge(dense, nodes_.size());
    dense.resize(nodes_.size());
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
        dense[i].id = nodes_[i].id;
        if (!nodes_[i].is_name) continue;
        if (const IdFigures* f = stats.find(nodes_[i].id)) add(dense[i], *f);
    }
    for (std::size_t i = nodes_.size(); i-- > 1;) add(dense[nodes_[i].parent], dense[i]);
    detail::reserve_huge(by_node, static_cast<std::size_t>(std::count_if(
                                      dense.begin(), dense.end(), [](const IdFigures& f) { return f.pixels > 0; })));
    for (TreeIndex i = 0; i < dense.size(); ++i)
        if (dense[i].pixels > 0) by_node.emplace_back(i, dense[i]);
    return TreeFigures(std::move(by_node));
}

namespace {

// The literal text a glob starts with, unescaped, up to its first wildcard (or a '[' that may
// open a set, or a trailing '\\'): every name it matches starts with it.
std::string literal_prefix(std::string_view glob) {
    std::string prefix;
    for (std::size_t i = 0; i < glob.size(); ++i) {
        const char c = glob[i];
        if (c == '*' || c == '?' || c == '[') break;
        if (c == '\\') {
            if (++i == glob.size()) break;
            prefix += glob[i];
            continue;
        }
        prefix += c;
    }
    return prefix;
}

// Whether every name `entry` can select lies in the subtree of `node`: a name of the subtree, an
// ID that only its names have, or a pattern whose literal start is the node's path and then a
// separator (so its matches are descendants; a node at the depth limit has none).
bool only_inside(const MatteEntry& entry, const ManifestTree& tree, TreeIndex node, std::size_t depth) {
    switch (entry.kind) {
        case MatteEntry::Kind::Name: {
            const auto at = tree.find_name(entry.text);
            return at && tree.in_subtree(*at, node);
        }
        case MatteEntry::Kind::Id: {
            const std::vector<std::string_view> names = tree.manifest().names_for(entry.id);
            return !names.empty() && std::all_of(names.begin(), names.end(), [&](std::string_view name) {
                const auto at = tree.find_name(name);
                return at && tree.in_subtree(*at, node);
            });
        }
        case MatteEntry::Kind::Pattern: {
            if (depth + 1 >= kMaxTreeDepth) return false;
            const std::string prefix = literal_prefix(entry.text);
            const std::string_view path = tree.nodes()[node].path;
            return prefix.size() > path.size() && std::string_view(prefix).substr(0, path.size()) == path &&
                   tree.separators().find(prefix[path.size()]) != std::string::npos;
        }
    }
    return false;
}

}  // namespace

void select_subtree(MatteList& list, const ManifestTree& tree, TreeIndex node, bool selected) {
    if (node == 0 || node >= tree.nodes().size())
        throw Error(fmt::format("select_subtree: node {} is not a subtree a matte list can name", node));
    std::size_t depth = 0;
    for (TreeIndex at = node; at != 0; at = tree.nodes()[at].parent) ++depth;
    const Manifest& manifest = tree.manifest();

    // The answer as a set of IDs: the list's selection (as resolve reads it, a list of only
    // exclusions included) with or without the subtree.
    const IdSet subtree = tree.subtree_ids(node);
    IdSet target = list.resolve(&manifest);
    for (const Id id : subtree) {
        if (selected) target.insert(id);
        else target.erase(id);
    }

    // Entries whose matches all lie inside the subtree change nothing outside it: dropped, the
    // subtree's own entries (or none) say the rest. The shortest list that selects the target wins.
    MatteList kept;
    for (const MatteEntry& e : list.entries())
        if (!only_inside(e, tree, node, depth)) kept.add(e);
    std::vector<MatteEntry> own = tree.subtree_entries(node);
    if (!selected)
        for (MatteEntry& e : own) e.exclude = true;
    const auto with = [](const MatteList& base, const std::vector<MatteEntry>& more) {
        MatteList out = base;
        for (const MatteEntry& e : more) out.add(e);
        return out;
    };
    std::vector<MatteList> candidates;
    if (target.empty()) candidates.emplace_back();
    candidates.push_back(kept);            // a pattern above selects it, or it is gone already
    candidates.push_back(with(kept, own));  // the subtree's entries added
    if (selected) {
        candidates.push_back(MatteList(own));                                   // the selection lay inside it
        candidates.push_back(with(MatteList({MatteEntry::pattern("*")}), kept.entries()));  // every name but ...
    } else {
        candidates.push_back(with(with(MatteList({MatteEntry::pattern("*")}), kept.entries()), own));
    }
    for (MatteList& candidate : candidates)
        if (candidate.resolve(&manifest) == target) {
            list = std::move(candidate);
            return;
        }
    // Only an exclusion outside the subtree that removes part of it can leave an add undone.
    const std::string_view path = tree.nodes()[node].path;
    for (const MatteEntry& e : kept.entries()) {
        if (!e.exclude) continue;
        MatteEntry as_inclusion = e;
        as_inclusion.exclude = false;
        const IdSet removed = MatteList({as_inclusion}).resolve(&manifest);
        if (std::any_of(removed.begin(), removed.end(), [&](Id id) { return subtree.count(id) != 0; }))
            throw Error(fmt::format("cannot {} {}: the exclusion {} still removes part of it; remove that exclusion "
                                    "first",
                                    selected ? "add" : "remove", path, e.format()));
    }
    throw Error(fmt::format("cannot {} {} exactly with the matte list's entries", selected ? "add" : "remove", path));
}

}  // namespace cryptomatte
