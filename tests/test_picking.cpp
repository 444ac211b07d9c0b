// Picking exactly as the Psyop Nuke gizmo does it: the gizmo's own picker sequences
// (cryptomatte_utilities_tests.py: keying, multiselect, single selection, numeric matte
// lists, bogus manifests), replayed on a small synthetic EXR with the gizmo sample's names,
// and the rule behind them: a pick changes the selection by exactly one ID, whatever the
// list held before.
#include "support/synthetic_exr.h"

#include <cryptomatte/frame.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/nodes/keyer.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <random>
#include <string>
#include <vector>

using namespace cryptomatte;
using namespace cryptomatte::test;
using Action = Keyer::PickAction;

namespace {

const Id kBunny = id_from_name("bunny");
const Id kHeroflower = id_from_name("heroflower");
const Id kSet = id_from_name("set");
const Id kFlowerA = id_from_name("flowerA");
const Id kFlowerB = id_from_name("flowerB");

// The gizmo test's pickers, one column each (both rows alike).
struct Pixel {
    int x;
};
constexpr Pixel kBlack{0};       // background only
constexpr Pixel kFloweredge{1};  // heroflower over black: partial coverage
constexpr Pixel kBunnyPx{2};     // bunny, all of the pixel
constexpr Pixel kSetPx{3};       // set, all of the pixel
constexpr Pixel kBunnyflower{4}; // bunny in rank 0, heroflower in rank 1
constexpr Pixel kFlowers{5};     // flowerA and flowerB, half each

std::string full_manifest() {
    std::string json = "{";
    for (const char* name : {"bunny", "heroflower", "set", "flowerA", "flowerB"})
        json += fmt::format("{}\"{}\":\"{}\"", json.size() > 1 ? "," : "", name, id_to_hex(id_from_name(name)));
    return json + "}";
}

// manifest: the embedded JSON, or "" for none at all.
Frame gizmo_frame(const TempDir& dir, const std::string& manifest) {
    SyntheticExr spec;
    spec.type_name = "uCryptoAsset";
    spec.display = spec.data = Box{0, 0, 5, 1};
    spec.pixel = [](int x, int) -> RankList {
        switch (x) {
            case 1: return {{kHeroflower, 0.6f}};
            case 2: return {{kBunny, 1.0f}};
            case 3: return {{kSet, 1.0f}};
            case 4: return {{kBunny, 0.55f}, {kHeroflower, 0.45f}};
            case 5: return {{kFlowerA, 0.5f}, {kFlowerB, 0.5f}};
            default: return {};
        }
    };
    spec.with_metadata(manifest);
    const auto path = dir / "bunny_CryptoAsset.exr";
    write_exr(path, spec);
    return load_frame(CryptomatteFile::open(path));
}

class GizmoPicking : public ::testing::Test {
protected:
    void use(const std::string& manifest) { frame_ = gizmo_frame(dir_, manifest); }
    void SetUp() override { use(full_manifest()); }

    void key(Pixel p) { keyer_.pick(frame_, p.x, 0, Action::Add); }
    void rm(Pixel p) { keyer_.pick(frame_, p.x, 0, Action::Remove); }
    void set_list(const std::string& list) { keyer_.parameters().set("matte_list", list); }
    std::string list() const { return keyer_.parameters().get_string("matte_list"); }

    // The gizmo sorts its entries (case-insensitively); ours keep the order they came in.
    // Compared as the gizmo would show them.
    std::string as_gizmo_shows() const {
        std::vector<std::string> entries;
        const MatteList parsed = MatteList::parse(list());
        for (const MatteEntry& e : parsed.entries()) entries.push_back(e.format());
        std::sort(entries.begin(), entries.end(), [](const std::string& a, const std::string& b) {
            return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end(), [](char x, char y) {
                return std::tolower(static_cast<unsigned char>(x)) < std::tolower(static_cast<unsigned char>(y));
            });
        });
        std::string out;
        for (const std::string& e : entries) out += (out.empty() ? "" : ", ") + e;
        return out;
    }

    TempDir dir_;
    Frame frame_;
    Keyer keyer_;
};

}  // namespace

TEST_F(GizmoPicking, TheHashesAreTheGizmos) {
    // The numbers the gizmo's tests spell out, as <%.12g>.
    EXPECT_EQ(MatteEntry::raw_id(kBunny).format(), "<3.36000126251e-27>");
    EXPECT_EQ(MatteEntry::raw_id(kSet).format(), "<7.36562399642e+18>");
    EXPECT_EQ(MatteEntry::raw_id(kHeroflower).format(), "<2.07262543558e+26>");
}

TEST_F(GizmoPicking, KeyingNothingAndPartialBlack) {
    key(kBlack);
    EXPECT_EQ(list(), "");
    key(kFloweredge);
    EXPECT_EQ(list(), "heroflower");
}

TEST_F(GizmoPicking, Multiselect) {
    // Over partial black: the second and third picks find nothing new.
    key(kFloweredge);
    key(kFloweredge);
    key(kFloweredge);
    EXPECT_EQ(list(), "heroflower");

    set_list("");
    key(kBunnyflower);
    key(kBlack);
    key(kBunnyflower);
    EXPECT_EQ(as_gizmo_shows(), "bunny, heroflower");
    key(kSetPx);
    EXPECT_EQ(as_gizmo_shows(), "bunny, heroflower, set");
    rm(kBunnyPx);
    rm(kBlack);
    rm(kFloweredge);
    EXPECT_EQ(list(), "set");
}

TEST_F(GizmoPicking, SingleSelectionReplacesAndNeverFlickers) {
    set_list("bunny, heroflower, set");
    keyer_.parameters().set("single_selection", true);
    EXPECT_EQ(list(), "bunny, heroflower, set");  // turning it on changes nothing yet
    key(kSetPx);
    EXPECT_EQ(list(), "set");  // the picked object was selected already: still exactly it
    for (int i = 0; i < 5; ++i) {
        key(kBlack);
        EXPECT_EQ(list(), "");  // a pick on the background clears the list, as in the gizmo
        key(kBunnyflower);
        EXPECT_EQ(list(), "bunny") << "flickering on partial pixels, round " << i;
    }
    for (int i = 0; i < 3; ++i) {
        key(kBunnyflower);
        EXPECT_EQ(list(), "bunny");  // repeated picks at one pixel never alternate ranks
    }
}

TEST_F(GizmoPicking, NumericMatteListsWithAnEmptyManifest) {
    use("{}");
    key(kBunnyPx);
    EXPECT_EQ(list(), "<3.36000126251e-27>");

    // Adding by number what is selected by name adds nothing.
    set_list("bunny");
    key(kBunnyPx);
    EXPECT_EQ(list(), "bunny");
    // Removing by number what is selected by name removes the name.
    rm(kBunnyPx);
    EXPECT_EQ(list(), "");

    set_list("bunny, heroflower");
    key(kSetPx);
    rm(kBunnyPx);
    EXPECT_EQ(as_gizmo_shows(), "<7.36562399642e+18>, heroflower");
    key(kBunnyPx);
    EXPECT_EQ(as_gizmo_shows(), "<3.36000126251e-27>, <7.36562399642e+18>, heroflower");
}

TEST_F(GizmoPicking, NameModificationsWithAManifest) {
    set_list("<3.36000126251e-27>, <7.36562399642e+18>, heroflower");
    rm(kBunnyPx);
    rm(kSetPx);
    rm(kFloweredge);
    rm(kFloweredge);
    EXPECT_EQ(list(), "");
    key(kBunnyPx);
    key(kSetPx);
    EXPECT_EQ(list(), "bunny, set");
    EXPECT_EQ(keyer_.selection(frame_), (IdSet{kBunny, kSet}));
}

TEST_F(GizmoPicking, AddingToAListOfOnlyExclusions) {
    // "Everything but bunny and set": picking both back gives everything, not nothing.
    set_list("-bunny, -set");
    key(kBunnyPx);
    EXPECT_EQ(list(), "-set");
    key(kSetPx);
    EXPECT_EQ(list(), "*");
    EXPECT_EQ(keyer_.selection(frame_), (IdSet{kBunny, kHeroflower, kSet, kFlowerA, kFlowerB}));
}

TEST_F(GizmoPicking, RemovingANameWithoutAManifestDropsIt) {
    use("");
    set_list("bunny");
    rm(kBunnyPx);
    EXPECT_EQ(list(), "");  // not "bunny, -<3.36000126251e-27>"
}

TEST_F(GizmoPicking, BogusAndMissingManifestsStillKey) {
    for (const std::string manifest : {"{broken}", ""}) {
        SCOPED_TRACE(manifest);
        use(manifest);
        set_list("");
        key(kBunnyPx);
        EXPECT_EQ(list(), "<3.36000126251e-27>");
    }
    // The broken one is said, with its code, and the type stays usable.
    use("{broken}");
    ASSERT_EQ(frame_.warnings.size(), 1u);
    EXPECT_EQ(frame_.warnings[0].code, "manifest-unreadable");
    EXPECT_EQ(frame_.warnings[0].message.rfind("manifest is not valid JSON at byte 1 (line 1, column 2)", 0), 0u)
        << frame_.warnings[0].message;
    EXPECT_TRUE(frame_.warnings[0].message.ends_with("; going on without names")) << frame_.warnings[0].message;
}

TEST_F(GizmoPicking, AddingLiftsAnExclusionInsteadOfASecondSpelling) {
    set_list("bunny, -<3.36000126251e-27>, heroflower");
    key(kBunnyPx);
    EXPECT_EQ(list(), "bunny, heroflower");
    set_list("flower*, -flowerA");
    key(kFlowers);
    EXPECT_EQ(list(), "flower*");
    // An excluded pattern gives way to the names it matches but the picked one.
    set_list("*, -flower*");
    key(kFlowers);  // rank 0: flowerA
    EXPECT_EQ(list(), "*, -flowerB");
}

TEST_F(GizmoPicking, RemovingWhatAPatternSelectsExcludesIt) {
    // The documented deviation: the gizmo expands the wildcard instead.
    set_list("flower*");
    rm(kFlowers);
    EXPECT_EQ(list(), "flower*, -flowerA");
    EXPECT_EQ(keyer_.selection(frame_), IdSet{kFlowerB});
    // Exclusions that only trimmed the removed entry go with it, else "-x" alone would mean
    // everything but x.
    set_list("bunny, -set");
    rm(kBunnyPx);
    EXPECT_EQ(list(), "");
}

// The rule behind every case: a pick changes the selection by exactly the picked ID, for any
// list, with and without a manifest.
TEST(Picking, APickChangesTheSelectionByExactlyOneId) {
    TempDir dir;
    const std::vector<std::string> pool = {
        "bunny", "heroflower", "set", "flowerA", "flowerB", "flower*", "*", "-bunny", "-set", "-flower*",
        "<3.36000126251e-27>", "-<7.36562399642e+18>", "-<2.07262543558e+26>", "h*", "-*A", "torus", "-torus"};
    std::mt19937 random(1234);
    std::size_t checked = 0;
    for (const std::string manifest : {full_manifest(), std::string("{}")}) {
        const Frame frame = gizmo_frame(dir, manifest);
        const Manifest& names = *frame.cryptomatte("").manifest;
        for (int round = 0; round < 400; ++round) {
            std::string text;
            const int n = static_cast<int>(random() % 4);
            for (int i = 0; i < n; ++i) text += (i ? ", " : "") + pool[random() % pool.size()];
            for (const Id id : {kBunny, kHeroflower, kSet, kFlowerA, kFlowerB}) {
                const MatteList before = MatteList::parse(text);
                const IdSet selected = before.resolve(&names);
                MatteList added = before;
                added.add_id(id, &names);
                IdSet expected = selected;
                expected.insert(id);
                EXPECT_EQ(added.resolve(&names), expected) << "add to \"" << text << "\" gave \"" << added.format() << "\"";
                MatteList removed = before;
                removed.remove_id(id, &names);
                expected = selected;
                expected.erase(id);
                EXPECT_EQ(removed.resolve(&names), expected)
                    << "remove from \"" << text << "\" gave \"" << removed.format() << "\"";
                ++checked;
            }
        }
    }
    EXPECT_EQ(checked, 4000u);
}

TEST(Keyer, MatteOnlyPutsTheMatteInRgbAndA) {
    TempDir dir;
    Frame frame = gizmo_frame(dir, full_manifest());
    frame.image = FloatImage(Box{0, 0, 5, 1}, frame.display_window(), {"R", "G", "B", "A"});
    std::fill(frame.image.pixels.begin(), frame.image.pixels.end(), 0.25f);
    Keyer keyer;
    keyer.parameters().set("matte_list", std::string("bunny"));
    keyer.parameters().set("output_channel", std::string("matte"));
    keyer.parameters().set("matte_only", true);
    const Frame out = keyer.evaluate(frame);
    for (const char* c : {"R", "G", "B", "A", "matte"}) {
        SCOPED_TRACE(c);
        const std::size_t channel = *out.image.find_channel(c);
        EXPECT_FLOAT_EQ(out.image.at(2, 0, channel), 1.0f);   // bunny
        EXPECT_FLOAT_EQ(out.image.at(4, 0, channel), 0.55f);  // bunny over heroflower
        EXPECT_FLOAT_EQ(out.image.at(3, 1, channel), 0.0f);   // set: not the input's 0.25
    }
    keyer.parameters().set("matte_only", false);
    const Frame keyed = keyer.evaluate(frame);
    EXPECT_FLOAT_EQ(keyed.image.at(3, 1, *keyed.image.find_channel("A")), 0.25f);  // the input's
}
