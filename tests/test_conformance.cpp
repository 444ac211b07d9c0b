// The official Psyop sample images, bundled in samples/psyop, with their known values
// (docs/conformance.md). Every clone runs them all: nothing here skips.
#include "support/fixtures.h"

#include <cryptomatte/file.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/pick.h>
#include <cryptomatte/rank_image.h>

#include <gtest/gtest.h>

#include <filesystem>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

const fs::path kDir = kSamples;

double named_sum(const CryptomatteFile& file, const CryptomatteType& type, const std::string& list) {
    return compute_matte(file, type, MatteList::parse(list).resolve(type.manifest.get())).sum();
}

}  // namespace

TEST(Conformance, MultichannelTypes) {
    const auto file = CryptomatteFile::open(kDir / "multichannel.exr");
    ASSERT_EQ(file.types().size(), 3u);
    EXPECT_EQ(file.type("crypto_asset").manifest->size(), 2u);
    EXPECT_EQ(file.type("crypto_material").manifest->size(), 4u);
    EXPECT_EQ(file.type("crypto_object").manifest->size(), 407u);
    for (const CryptomatteType& t : file.types()) {
        EXPECT_EQ(t.rank_count(), 6u) << t.name();
        EXPECT_EQ(t.layout.preview.size(), 3u) << t.name();  // half previews, never ranks
        EXPECT_EQ(t.display_window, (Box{0, 0, 127, 127}));
        EXPECT_TRUE(t.manifest->collisions().empty());
    }
    // Every pixel's coverages sum to about 1: Arnold stores the background as a rank.
    const CryptomatteType& asset = file.type("crypto_asset");
    IdSet everything{kBackgroundId};
    for (const ManifestEntry& e : asset.manifest->entries()) everything.insert(e.id);
    const double total = compute_matte(file, asset, everything).sum();
    EXPECT_NEAR(total / (128.0 * 128.0), 1.0, 0.01);
}

TEST(Conformance, SidecarManifest) {
    const auto file = CryptomatteFile::open(kDir / "sidecar_manifest.exr");
    const CryptomatteType& t = file.type("");
    EXPECT_EQ(t.name(), "crypto_asset");
    EXPECT_EQ(t.manifest_source, ManifestSource::Sidecar);
    EXPECT_EQ(t.sidecar_path.filename(), "sidecar_manifest.crypto_asset.json");
    EXPECT_EQ(t.manifest->size(), 8u);
    EXPECT_EQ(t.manifest->find("default"), 0x42c9679fu);
    EXPECT_EQ(t.layout.ranks[0].id.name, "crypto_asset00.red");
    EXPECT_GT(named_sum(file, t, "default"), 0.0);
}

TEST(Conformance, SpecialCharacters) {
    const auto file = CryptomatteFile::open(kDir / "special_chars.exr");
    const CryptomatteType& t = file.type("");
    ASSERT_EQ(t.manifest->size(), 4u);
    // Each name, written through the matte-list grammar, selects exactly its own ID and
    // has a matte in the image.
    for (const ManifestEntry& e : t.manifest->entries()) {
        const std::string written = MatteList({MatteEntry::name(e.name)}).format();
        const IdSet set = MatteList::parse(written).resolve(t.manifest.get());
        EXPECT_EQ(set, IdSet{e.id}) << written;
        EXPECT_GT(named_sum(file, t, written), 0.0) << written;
    }
}

TEST(Conformance, CornellBoxCoverageSums) {
    const auto file = CryptomatteFile::open(kDir / "cornellBox_CryptoWildcard.0001.exr");
    const CryptomatteType& t = file.type("");
    EXPECT_EQ(t.name(), "uCryptoWildcard");
    EXPECT_EQ(t.data_window, (Box{167, 0, 792, 539}));
    EXPECT_EQ(t.display_window, (Box{0, 0, 959, 539}));
    EXPECT_EQ(t.compression, "zips");
    EXPECT_EQ(t.manifest->size(), 7u);
    const std::pair<const char*, double> expected[] = {
        {"has_n_asterisk", 105228.7475}, {"Rect_]_left", 60322.0764},
        {"Rect_[]_right", 51411.4461},   {"rect_[_top", 37942.0574},
        {"has_*_asterisk", 37868.6224},  {"rect_][_bot", 30633.2831},
        {"sphere_?_2", 12589.8812},
    };
    std::vector<IdSet> sets;
    for (const auto& [name, sum] : expected) {
        const Id id = *t.manifest->find(name);
        sets.push_back({id});
        EXPECT_NEAR(compute_matte(file, t, {id}).sum(), sum, 1e-3) << name;
    }
    // The same sums from one pass over the file.
    const FloatImage all = compute_mattes(file, t, sets);
    for (std::size_t c = 0; c < sets.size(); ++c)
        EXPECT_NEAR(all.sum(c), expected[c].second, 1e-3) << expected[c].first;
    // Wildcards, on the real manifest.
    EXPECT_NEAR(named_sum(file, t, "*Rect*"), 60322.0764 + 51411.4461, 2e-3);
    EXPECT_NEAR(named_sum(file, t, R"(has_\*_asterisk)"), 37868.6224, 1e-3);
    EXPECT_NEAR(named_sum(file, t, "*asterisk, -has_n*"), 37868.6224, 1e-3);
}

TEST(Conformance, CornellBoxNukePickPositions) {
    const auto file = CryptomatteFile::open(kDir / "cornellBox_CryptoWildcard.0001.exr");
    const CryptomatteType& t = file.type("");
    const int row = nuke_to_display_y(t.display_window, 150);
    EXPECT_EQ(row, 389);
    const PickResult asterisk = pick(file, t, 600, row);
    ASSERT_TRUE(asterisk.inside_data_window);
    ASSERT_EQ(asterisk.ranks.size(), 6u);
    EXPECT_EQ(asterisk.ranks[0].names, std::vector<std::string>{"has_*_asterisk"});
    EXPECT_FLOAT_EQ(asterisk.ranks[0].coverage, 1.0f);
    const PickResult sphere = pick(file, t, 350, row);
    ASSERT_FALSE(sphere.ranks.empty());
    EXPECT_EQ(sphere.ranks[0].names, std::vector<std::string>{"sphere_?_2"});
    // Outside the data window, inside the display window.
    const PickResult edge = pick(file, t, 100, row);
    EXPECT_TRUE(edge.inside_display_window);
    EXPECT_FALSE(edge.inside_data_window);

    // From the ranks in memory (the viewer's pick): the same samples, reading nothing.
    const RankImage ranks = read_ranks(file, t, t.data_window);
    for (const int x : {600, 350, 100}) {
        const PickResult from_file = pick(file, t, x, row);
        const PickResult held = pick(ranks, *t.manifest, x, row);
        EXPECT_EQ(held.inside_display_window, from_file.inside_display_window) << x;
        EXPECT_EQ(held.inside_data_window, from_file.inside_data_window) << x;
        ASSERT_EQ(held.ranks.size(), from_file.ranks.size()) << x;
        for (std::size_t r = 0; r < held.ranks.size(); ++r) {
            EXPECT_EQ(held.ranks[r].id, from_file.ranks[r].id) << x << " rank " << r;
            EXPECT_EQ(held.ranks[r].coverage, from_file.ranks[r].coverage) << x << " rank " << r;
            EXPECT_EQ(held.ranks[r].names, from_file.ranks[r].names) << x << " rank " << r;
        }
    }
    EXPECT_EQ(pick(ranks, *t.manifest, 600, row).ranks[0].names, std::vector<std::string>{"has_*_asterisk"});
    EXPECT_FALSE(pick(ranks, *t.manifest, 600, row).ranks[0].empty());
}

TEST(Conformance, CornellBoxGizmoPairs) {
    const auto file = CryptomatteFile::open(kDir / "cornellBox_CryptoWildcard.0001.exr");
    const CryptomatteType& t = file.type("");
    const auto expand = [&](const char* list) {
        return MatteList::parse(list).expanded(*t.manifest).format();
    };
    // Wildcard expansion on the file's own manifest, as the gizmo's tests write it.
    EXPECT_EQ(expand(R"("has_\*_asterisk", sphere_*)"), R"("has_\*_asterisk", "sphere_\?_2")");
    EXPECT_EQ(expand("*Rect*"), R"("Rect_\[\]_right", "Rect_\]_left")");
    EXPECT_EQ(expand("*rect*"), R"("rect_\[_top", "rect_\]\[_bot")");
    EXPECT_EQ(expand("flower?"), "");
    // Picking writes the name in the same form.
    const int row = nuke_to_display_y(t.display_window, 150);
    MatteList picked;
    for (int x : {600, 350}) picked.add(MatteEntry::name(pick(file, t, x, row).ranks[0].names[0]));
    EXPECT_EQ(picked.format(), R"("has_\*_asterisk", "sphere_\?_2")");
}

TEST(Conformance, CornellBoxSecondFrame) {
    // Frame 2 renames a sphere: sphere_?_2 is gone and sphere_*_1 (a literal star) is new.
    const auto file = CryptomatteFile::open(kDir / "second_frame/cornellBox_CryptoWildcard.0002.exr");
    const CryptomatteType& t = file.type("");
    EXPECT_EQ(t.name(), "uCryptoWildcard");
    ASSERT_EQ(t.manifest->size(), 7u);
    EXPECT_FALSE(t.manifest->find("sphere_?_2"));
    const std::vector<std::pair<std::string, double>> sums = {
        {"rect_[_top", 37839.8392},  {"has_*_asterisk", 37875.6155}, {"rect_][_bot", 30628.0339},
        {"Rect_[]_right", 51437.1408}, {"has_n_asterisk", 101935.5088}, {"sphere_*_1", 15942.3540},
        {"Rect_]_left", 60339.4777},
    };
    for (const auto& [name, sum] : sums)
        EXPECT_NEAR(named_sum(file, t, MatteEntry::name(name).format()), sum, 1e-3) << name;
    EXPECT_NEAR(named_sum(file, t, "*"), 335997.9698, 1e-2);
    // The wildcard that meant the other sphere on frame 1 means this one now.
    EXPECT_NEAR(named_sum(file, t, "sphere_*"), 15942.3540, 1e-3);
}
