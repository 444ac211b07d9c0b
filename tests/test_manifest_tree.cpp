// Manifests as trees by namespace (cryptomatte/manifest_tree.h): the structure on hand-made
// manifests, the entries that select a subtree exactly, and the figures summed per node.
#include "support/fixtures.h"

#include <cryptomatte/coverage_stats.h>
#include <cryptomatte/file.h>
#include <cryptomatte/manifest_tree.h>
#include <cryptomatte/matte_list.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

using namespace cryptomatte;
using namespace cryptomatte::test;

namespace {

Manifest manifest_of_names(const std::vector<std::string>& names) {
    Manifest m;
    for (const std::string& name : names) m.add(name, id_from_name(name));
    return m;
}

// The tree, one node a line, indented two spaces a level: "label (names)", '*' for a name.
std::string outline(const ManifestTree& tree, TreeIndex at = 0, int depth = -1) {
    std::string out;
    const TreeNode& node = tree.nodes()[at];
    if (at != 0)
        out += std::string(static_cast<std::size_t>(2 * depth), ' ') + std::string(node.label()) +
               (node.is_name ? "*" : "") + " (" + std::to_string(node.names) + ")\n";
    for (const TreeIndex child : tree.children(at)) out += outline(tree, child, depth + 1);
    return out;
}

// The names a node's subtree holds, from the tree itself.
std::set<std::string> subtree_names(const ManifestTree& tree, TreeIndex at) {
    std::set<std::string> out;
    const TreeNode& node = tree.nodes()[at];
    if (node.is_name) out.emplace(node.path);
    for (const TreeIndex child : tree.children(at)) out.merge(subtree_names(tree, child));
    return out;
}

// The names the node's entries select in the manifest, through the matte-list grammar's own
// text (formatted and parsed back, as a host writes it into a matte list).
std::set<std::string> selected_names(const ManifestTree& tree, TreeIndex at, const Manifest& manifest) {
    const MatteList list = MatteList::parse(MatteList(tree.subtree_entries(at)).format());
    const IdSet ids = list.resolve(&manifest);
    std::set<std::string> out;
    for (const ManifestEntry& e : manifest.entries())
        if (ids.count(e.id)) out.insert(e.name);
    return out;
}

}  // namespace

TEST(ManifestTree, NamespacesParentsThatAreNamesAndSubtreeCounts) {
    const Manifest m = manifest_of_names({"/set/room/chair01/leg2", "/set/room/chair01/leg1", "/set/room", "chair01:seat",
                                          "chair01:back", "/obj/instance1:instances:12", "lamp"});
    const ManifestTree tree(m);
    EXPECT_EQ(outline(tree),
              "/obj (1)\n"
              "  /instance1 (1)\n"
              "    :instances (1)\n"
              "      :12* (1)\n"
              "/set (3)\n"
              "  /room* (3)\n"
              "    /chair01 (2)\n"
              "      /leg1* (1)\n"
              "      /leg2* (1)\n"
              "chair01 (2)\n"
              "  :back* (1)\n"
              "  :seat* (1)\n"
              "lamp* (1)\n");
    EXPECT_EQ(tree.root().names, 7u);
    const std::optional<TreeIndex> room = tree.find("/set/room");
    ASSERT_TRUE(room);
    const TreeNode& node = tree.nodes()[*room];
    EXPECT_TRUE(node.is_name);
    EXPECT_EQ(node.id, id_from_name("/set/room"));
    EXPECT_EQ(node.path, "/set/room");
    EXPECT_EQ(node.label(), "/room");
    EXPECT_EQ(tree.nodes()[node.parent].path, "/set");
    EXPECT_FALSE(tree.find("/set/roo"));
    EXPECT_FALSE(tree.find("/set/room/chair02"));
    EXPECT_EQ(tree.find(""), TreeIndex{0});
}

TEST(ManifestTree, EmptySegmentsUtf8AndOtherSeparators) {
    const Manifest m = manifest_of_names({"a//b", "a:", "a", "/", "кролик/уши", "кролик/лапа", "x.y.z"});
    const ManifestTree tree(m);
    EXPECT_EQ(outline(tree),
              "/* (1)\n"
              "a* (3)\n"
              "  / (1)\n"
              "    /b* (1)\n"
              "  :* (1)\n"
              "x.y.z* (1)\n"
              "кролик (2)\n"
              "  /лапа* (1)\n"
              "  /уши* (1)\n");
    // Separators changed: '.' splits, '/' and ':' do not.
    EXPECT_EQ(outline(ManifestTree(m, ".")),
              "/* (1)\n"
              "a* (1)\n"
              "a//b* (1)\n"
              "a:* (1)\n"
              "x (1)\n"
              "  .y (1)\n"
              "    .z* (1)\n"
              "кролик/лапа* (1)\n"
              "кролик/уши* (1)\n");
    // A name of 100,000 separators is split into kMaxTreeDepth levels, the rest kept in the last.
    const std::string deep(100000, '/');
    const Manifest hostile = manifest_of_names({deep + "x", "/a"});
    const ManifestTree bounded(hostile);
    std::size_t depth = 0;
    TreeIndex at = *bounded.find(deep + "x");
    for (; at != 0; at = bounded.nodes()[at].parent) ++depth;
    EXPECT_EQ(depth, kMaxTreeDepth);
    EXPECT_EQ(bounded.nodes()[*bounded.find(deep + "x")].label().size(), 100001 - (kMaxTreeDepth - 1));
    EXPECT_TRUE(bounded.nodes()[*bounded.find(deep + "x")].is_name);
        // No separators: a flat list.
    EXPECT_EQ(ManifestTree(m, "").children(0).size(), 7u);
    EXPECT_EQ(error_text([&] { ManifestTree(m, "/\xc3\xa9"); }),
              "the tree's separators '/\xc3\xa9' must be ASCII: a byte of a UTF-8 character would split the character");
}

TEST(ManifestTree, SubtreeEntriesSelectExactlyTheSubtreeWhateverTheNamesHold) {
    const Manifest m = manifest_of_names({"/set/r*om/a", "/set/r*om/b", "/set/r*om", "/set/r*omX", "/set/rXom/c",
                                          "/set/r?om:d", "/set/r?om/e", "/set/[ab]/f", "/set/[ab]", "/set/a/g",
                                          "/set/back\\slash/h", "/set/\"quoted\"/i", "/set/\"quoted\"x", "/set2/j",
                                          "ns:obj:1", "ns:obj:10", "ns:obj", "ns:objX"});
    const ManifestTree tree(m);
    std::size_t checked = 0;
    for (TreeIndex i = 1; i < tree.nodes().size(); ++i) {
        EXPECT_EQ(selected_names(tree, i, m), subtree_names(tree, i)) << tree.nodes()[i].path;
        ++checked;
    }
    EXPECT_GT(checked, 20u);
    // The entries as a host writes them: a name and a pattern per separator.
    EXPECT_EQ(MatteList(tree.subtree_entries(*tree.find("/set/r*om"))).format(), R"("/set/r\*om", "/set/r\*om/*")");
    EXPECT_EQ(MatteList(tree.subtree_entries(*tree.find("/set/r?om"))).format(), R"("/set/r\?om/*", "/set/r\?om:*")");
    EXPECT_EQ(MatteList(tree.subtree_entries(*tree.find("ns"))).format(), "ns:*");
    EXPECT_TRUE(tree.subtree_entries(0).empty());
}

TEST(ManifestTree, FiguresSumOverSubtrees) {
    const CryptomatteFile file = CryptomatteFile::open(kMulti);
    const CryptomatteType& type = file.type("crypto_material");
    const ManifestTree tree(*type.manifest);
    const CoverageStats stats = coverage_stats(file, type);
    const TreeFigures figures = tree.subtree_figures(stats);
    // Every node's area is its names' own, added; the root's is every named ID's.
    for (TreeIndex i = 0; i < tree.nodes().size(); ++i) {
        double area = 0.0;
        std::size_t pixels = 0;
        for (const std::string& name : subtree_names(tree, i))
            if (const IdFigures* f = stats.find(*type.manifest->find(name))) area += f->area, pixels += f->pixels;
        EXPECT_NEAR(figures[i].area, area, 1e-6 * std::max(1.0, area)) << tree.nodes()[i].path;
        EXPECT_EQ(figures[i].pixels, pixels) << tree.nodes()[i].path;
    }
    // /shop/mat3 holds standard_surface1 and standard_surface1_3: its box joins theirs.
    const std::optional<TreeIndex> mat3 = tree.find("/shop/mat3");
    ASSERT_TRUE(mat3);
    const IdFigures* one = stats.find(*type.manifest->find("/shop/mat3/standard_surface1"));
    const IdFigures* three = stats.find(*type.manifest->find("/shop/mat3/standard_surface1_3"));
    ASSERT_TRUE(one && three);
    EXPECT_EQ(figures[*mat3].box, one->box.united(three->box));
    EXPECT_EQ(figures[*mat3].top_pixels, one->top_pixels + three->top_pixels);
}

namespace {

const Manifest& room_manifest() {
    static const Manifest m = manifest_of_names({"/set/room/chair01/leg2", "/set/room/chair01/leg1", "/set/room",
                                                 "/set/roomba", "/set/lamp", "chair01:seat", "chair01:back", "other"});
    return m;
}

// The list after selecting (or with `selected` false, excluding) the node at `path`, as text.
std::string after_selecting(const std::string& list_text, const std::string& path, bool selected) {
    const ManifestTree tree(room_manifest());
    MatteList list = MatteList::parse(list_text);
    select_subtree(list, tree, *tree.find(path), selected);
    return list.format();
}

}  // namespace

TEST(SelectSubtree, ListsStayShortAndFollowTheHierarchy) {
    // Adding a node writes its entries; names inside it give way to them, the rest stays.
    EXPECT_EQ(after_selecting("", "/set/room", true), R"(/set/room, /set/room/*)");
    EXPECT_EQ(after_selecting("/set/room/chair01/leg2, other, -/set/room/chair01/leg1", "/set/room", true),
              R"(other, /set/room, /set/room/*)");
    EXPECT_EQ(after_selecting("chair01:seat", "chair01", true), "chair01:*");
    // A pattern inside the node goes too; /set/room* also selects /set/roomba, so it stays, and
    // since it selects the whole node already, nothing is added.
    EXPECT_EQ(after_selecting("/set/room/chair01/*, /set/room*", "/set/room", true), "/set/room*");
    EXPECT_EQ(after_selecting("/set/room/chair01/*, /set/roo?", "/set/room", true),
              "/set/roo?, /set/room, /set/room/*");
    // Adding back what a pattern selects lifts the exclusion, rather than writing the name again.
    EXPECT_EQ(after_selecting("/set/*, -/set/lamp", "/set/lamp", true), "/set/*");
    // Removing what was added empties the list again rather than writing exclusions.
    EXPECT_EQ(after_selecting("other, /set/room, /set/room/*", "/set/room", false), "other");
    EXPECT_EQ(after_selecting("/set/room/chair01/leg2", "/set/room", false), "");
    EXPECT_EQ(after_selecting("", "/set/room", false), "");
    // Under a pattern that still selects it, the subtree becomes an exclusion.
    EXPECT_EQ(after_selecting("/set/*", "/set/room/chair01", false), R"(/set/*, -/set/room/chair01/*)");
    // A list of only exclusions (every name but those) stays one.
    EXPECT_EQ(after_selecting("-other", "/set/room", false), R"(-other, -/set/room, -/set/room/*)");
    EXPECT_EQ(after_selecting("-/set/room/chair01/leg1", "/set/room", true), "*");
    EXPECT_EQ(after_selecting("-other, -/set/room/chair01/leg1", "/set/room", true), "-other");
    // An ID entry of a name inside goes like the name.
    EXPECT_EQ(after_selecting(fmt::format("<{}>", id_to_float(id_from_name("chair01:back"))), "chair01", true),
              "chair01:*");
}

TEST(SelectSubtree, AnExclusionOutsideThatUndoesTheAddIsAnError) {
    const ManifestTree tree(room_manifest());
    MatteList list = MatteList::parse("*, -/set/*");
    EXPECT_EQ(error_text([&] { select_subtree(list, tree, *tree.find("/set/room"), true); }),
              "cannot add /set/room: the exclusion -/set/* still removes part of it; remove that exclusion first");
    EXPECT_EQ(list.format(), "*, -/set/*");
    EXPECT_EQ(error_text([&] { select_subtree(list, tree, 0, true); }),
              "select_subtree: node 0 is not a subtree a matte list can name");
}

// For every node of a manifest whose names hold the grammar's special characters, and a range of
// starting lists, the new list selects exactly the old selection plus or minus the subtree: set
// arithmetic on resolved IDs, not the function's own rules.
TEST(SelectSubtree, SelectsExactlyTheOldSelectionWithOrWithoutTheSubtree) {
    const Manifest m = manifest_of_names({"/set/r*om/a", "/set/r*om/b", "/set/r*om", "/set/r*omX", "/set/rXom/c",
                                          "/set/r?om:d", "/set/r?om/e", "/set/[ab]/f", "/set/[ab]", "/set/a/g",
                                          "/set/back\\slash/h", "/set/\"quoted\"/i", "/set/\"quoted\"x", "/set2/j",
                                          "ns:obj:1", "ns:obj:10", "ns:obj", "ns:objX", "a, b", "-dash"});
    const ManifestTree tree(m);
    const std::vector<std::string> lists = {"",
                                            "*",
                                            "/set/*",
                                            "-ns:*",
                                            "ns:obj:1, /set/r\\*om/a",
                                            "/set/*, -/set/r\\*om/*",
                                            "\"a, b\", \"-dash\", -/set/a/g",
                                            "-\"a, b\"",
                                            "ns:*, -ns:obj, /set/\\[ab\\]/f",
                                            // Inclusions all inside one node, an exclusion outside.
                                            "ns:obj:1, -/set/a/g",
                                            // Only exclusions that match nothing: nothing selected.
                                            "-nomatch*",
                                            "-/set/\\[ab\\]/f, -nomatch*"};
    std::size_t cases = 0, refused = 0;
    for (const std::string& text : lists)
        for (TreeIndex node = 1; node < tree.nodes().size(); ++node)
            for (const bool selected : {true, false}) {
                const MatteList before = MatteList::parse(text);
                IdSet expected = before.resolve(&m);
                for (const Id id : tree.subtree_ids(node)) {
                    if (selected) expected.insert(id);
                    else expected.erase(id);
                }
                MatteList after = before;
                try {
                    select_subtree(after, tree, node, selected);
                } catch (const Error&) {
                    ++refused;  // only an add undone by an exclusion outside
                    EXPECT_TRUE(selected) << text << " " << tree.nodes()[node].path;
                    EXPECT_EQ(after.format(), before.format());
                    continue;
                }
                // Through the text a host writes and reads back.
                EXPECT_EQ(MatteList::parse(after.format()).resolve(&m), expected)
                    << "'" << text << "' " << (selected ? "+ " : "- ") << tree.nodes()[node].path << " -> "
                    << after.format();
                ++cases;
            }
    EXPECT_EQ(cases + refused, lists.size() * (tree.nodes().size() - 1) * 2);
    EXPECT_GT(cases, 600u);
    EXPECT_GT(refused, 0u);  // "/set/*, -/set/r\*om/*" + /set/r*om/a, "-ns:*" + ns:obj: refused
}

// Levels a name shares with the one before are reused without a lookup, and children sorted
// only when they come unsorted: the tree must not depend on the order of the names. Random
// names over an alphabet of separators and the bytes around '/' in sort order ('!', '0'), in
// their order, sorted and reversed, give the same tree, and every name is found as a name.
TEST(ManifestTree, TheSameTreeWhateverTheOrderOfTheNames) {
    std::uint32_t state = 12345;
    const auto next = [&state] { return state = state * 1664525u + 1013904223u; };
    const std::string alphabet = "ab/:!0";
    std::set<std::string> unique;
    while (unique.size() < 400) {
        std::string name;
        const std::size_t length = 1 + next() % 9;
        for (std::size_t i = 0; i < length; ++i) name += alphabet[(next() >> 8) % alphabet.size()];
        unique.insert(name);
    }
    // And a node of hundreds of children that share a start (`ns:item_...`), sorted by key.
    const std::string leaf_alphabet = "ab!0\x01\xff";
    for (int i = 0; i < 300; ++i) {
        std::string name = "ns:item_";
        const std::size_t length = next() % 11;
        for (std::size_t k = 0; k < length; ++k) name += leaf_alphabet[(next() >> 8) % leaf_alphabet.size()];
        unique.insert(name);
    }
    std::vector<std::string> names(unique.begin(), unique.end());
    std::vector<std::string> shuffled = names;
    for (std::size_t i = shuffled.size(); i > 1; --i) std::swap(shuffled[i - 1], shuffled[next() % i]);
    std::vector<std::string> reversed(names.rbegin(), names.rend());
    const Manifest sorted_m = manifest_of_names(names), shuffled_m = manifest_of_names(shuffled),
                   reversed_m = manifest_of_names(reversed);
    const ManifestTree sorted(sorted_m), mixed(shuffled_m), backwards(reversed_m);
    EXPECT_EQ(outline(mixed), outline(sorted));
    EXPECT_EQ(outline(backwards), outline(sorted));
    EXPECT_EQ(mixed.nodes().size(), sorted.nodes().size());
    const std::span<const TreeIndex> items = mixed.children(*mixed.find("ns"));
    EXPECT_GT(items.size(), 64u);
    EXPECT_TRUE(std::is_sorted(items.begin(), items.end(), [&](TreeIndex a, TreeIndex b) {
        return mixed.nodes()[a].label() < mixed.nodes()[b].label();
    }));
    for (const std::string& name : names) {
        const auto at = mixed.find(name);
        ASSERT_TRUE(at) << name;
        EXPECT_TRUE(mixed.nodes()[*at].is_name) << name;
        EXPECT_EQ(mixed.nodes()[*at].path, name);
    }
}

// The empty name is a leaf under the root: found as a name, counted in the figures whichever way
// they are summed, and selected through its node like any other.
TEST(ManifestTree, TheEmptyNameIsANodeLikeAnyOther) {
    // Enough names that one ID is "few" (the sum through the manifest's index, not every node).
    const Manifest m = manifest_of_names({"", "a/b", "a/c", "a/d", "a/e", "a/f", "a/g", "a/h", "a/i", "a/j"});
    const ManifestTree tree(m);
    const std::optional<TreeIndex> empty = tree.find_name("");
    ASSERT_TRUE(empty);
    EXPECT_TRUE(tree.nodes()[*empty].is_name);
    EXPECT_EQ(tree.nodes()[*empty].id, id_from_name(""));
    EXPECT_FALSE(tree.find_name("a"));  // a prefix, not a name
    ASSERT_GT(tree.nodes().size(), 8u);
    // Figures of a frame that shows the empty name alone.
    CoverageStats stats;
    IdFigures f;
    f.id = id_from_name("");
    f.pixels = 3;
    f.area = 2.5;
    f.top_pixels = 2;
    f.box = Box{0, 0, 2, 0};
    stats.ids.push_back(f);
    const TreeFigures figures = tree.subtree_figures(stats);
    EXPECT_EQ(figures[*empty].pixels, 3u);
    EXPECT_EQ(figures[0].area, 2.5);
    EXPECT_EQ(figures[*tree.find("a")].pixels, 0u);
    MatteList list;
    select_subtree(list, tree, *empty, true);
    EXPECT_EQ(list.format(), "\"\"");
    EXPECT_EQ(list.resolve(&m), (IdSet{id_from_name("")}));
}
