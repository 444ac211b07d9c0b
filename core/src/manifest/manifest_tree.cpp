#include <cryptomatte/manifest_tree.h>

#include <fmt/format.h>

#include <algorithm>
#include <unordered_map>

namespace cryptomatte {

ManifestTree::ManifestTree(const Manifest& manifest, std::string_view separators) : separators_(separators) {
    for (const char c : separators_)
        if (static_cast<unsigned char>(c) >= 0x80)
            throw Error(fmt::format("the tree's separators '{}' must be ASCII: a byte of a UTF-8 character would "
                                    "split the character",
                                    separators_));
    bool is_separator[256] = {};
    for (const char c : separators_) is_separator[static_cast<unsigned char>(c)] = true;

    nodes_.push_back({});
    // Every prefix seen, for building; the finished tree is searched level by level instead.
    std::unordered_map<std::string_view, TreeIndex> made;
    made.reserve(manifest.size() * 2);
    made.emplace(std::string_view(), 0);
    const auto node_for = [&](std::string_view path, TreeIndex parent) {
        auto [it, added] = made.try_emplace(path, static_cast<TreeIndex>(nodes_.size()));
        if (added) {
            TreeNode node;
            node.path = path;
            node.label_start = nodes_[parent].path.size();
            node.parent = parent;
            nodes_.push_back(std::move(node));
            nodes_[parent].children.push_back(it->second);
        }
        return it->second;
    };
    for (const ManifestEntry& entry : manifest.entries()) {
        const std::string_view name = entry.name;
        TreeIndex at = 0;
        // A level ends before each separator; a leading separator belongs to the first level.
        for (std::size_t i = 1; i < name.size(); ++i)
            if (is_separator[static_cast<unsigned char>(name[i])]) at = node_for(name.substr(0, i), at);
        at = node_for(name, at);
        nodes_[at].is_name = true;
        nodes_[at].id = entry.id;
    }
    // Parents come before their children, so one backward pass sums the subtrees.
    for (TreeNode& node : nodes_) node.names = node.is_name ? 1 : 0;
    for (std::size_t i = nodes_.size(); i-- > 1;) nodes_[nodes_[i].parent].names += nodes_[i].names;
    for (TreeNode& node : nodes_)
        std::sort(node.children.begin(), node.children.end(),
                  [this](TreeIndex a, TreeIndex b) { return nodes_[a].label() < nodes_[b].label(); });
}

std::optional<TreeIndex> ManifestTree::find(std::string_view path) const {
    if (path.empty()) return TreeIndex{0};
    TreeIndex at = 0;
    std::size_t start = 0;
    for (std::size_t i = 1; i <= path.size(); ++i) {
        if (i < path.size() && separators_.find(path[i]) == std::string::npos) continue;
        const std::string_view label = path.substr(start, i - start);
        const std::vector<TreeIndex>& children = nodes_[at].children;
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
    for (const TreeIndex child : node.children) {
        const char separator = nodes_[child].label().front();
        if (starts.find(separator) == std::string::npos) starts += separator;
    }
    std::sort(starts.begin(), starts.end());
    for (const char separator : starts)
        entries.push_back(MatteEntry::pattern(escape_wildcards(node.path) + escape_wildcards(std::string(1, separator)) +
                                              "*"));
    return entries;
}

std::vector<IdFigures> ManifestTree::subtree_figures(const CoverageStats& stats) const {
    std::vector<IdFigures> figures(nodes_.size());
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
        figures[i].id = nodes_[i].id;
        if (!nodes_[i].is_name) continue;
        if (const IdFigures* f = stats.find(nodes_[i].id)) {
            figures[i].pixels = f->pixels;
            figures[i].area = f->area;
            figures[i].top_pixels = f->top_pixels;
            figures[i].box = f->box;
        }
    }
    for (std::size_t i = nodes_.size(); i-- > 1;) {
        IdFigures& parent = figures[nodes_[i].parent];
        parent.pixels += figures[i].pixels;
        parent.area += figures[i].area;
        parent.top_pixels += figures[i].top_pixels;
        parent.box = parent.box.united(figures[i].box);
    }
    return figures;
}

}  // namespace cryptomatte
