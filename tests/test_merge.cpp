// cryptomatte merge (cryptomatte/merge.h): the bundled scenes rendered whole, then split with the
// renderer's own options (objects held out, or --crop tiles), merged, and `cryptomatte diff WHOLE
// MERGED` as the proof; and the refusals.
#include "support/fixtures.h"
#include "support/run_command.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/diff.h>
#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/merge.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = fs::path(CRYPTOMATTE_SOURCE_DIR) / "samples/scenes";

void render(const std::string& scene, const fs::path& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> args{(kScenes / (scene + ".json")).string(), "-o", out.string(), "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    const CommandResult r = run_command(CRYPTOMATTE_RENDER, args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
}

// Every type of `whole` against `merged`, name by name: the largest difference of any name.
double largest_difference(const fs::path& whole, const fs::path& merged, std::string& verdicts) {
    const DiffReport report = diff(CryptomatteFile::open(whole), CryptomatteFile::open(merged));
    double largest = 0.0;
    for (const TypeDiff& t : report.types) {
        verdicts += fmt::format("{}: {} ({} names); ", t.type, to_string(t.verdict), t.names.size());
        for (const CoverageDiff& n : t.names) largest = std::max(largest, n.max_abs);
    }
    EXPECT_TRUE(report.types_only_in_a.empty() && report.types_only_in_b.empty()) << verdicts;
    EXPECT_EQ(report.verdict, DiffVerdict::Pass) << verdicts;
    return largest;
}

// A bundled scene and a matte list of its objects: held out of one render, the rest of the other.
struct Split {
    std::string scene;
    std::string objects;
};

class Scenes : public ::testing::TestWithParam<Split> {};

}  // namespace

// Objects split between two renders by holdouts. Each half is rendered with 32 ranks, so it keeps
// every ID its pixels hold (a half's background counts the other half's objects, and would
// otherwise take a rank the whole render gives a name); the merge cuts to the whole render's count.
// Mattes are then exactly the whole render's where no ID is in both halves; an ID in both (a
// material of objects on either side) adds two floats, so the tolerance is diff's default 1e-6:
// a few float roundings of coverage at most 1.
TEST_P(Scenes, ObjectsSplitByHoldoutsMergeIntoTheWholeRender) {
    TempDir dir;
    const std::string scene = GetParam().scene;
    render(scene, dir / "whole.exr");
    render(scene, dir / "a.exr", {"--holdout", GetParam().objects, "--ranks", "32"});
    render(scene, dir / "b.exr", {"--holdout", "-" + GetParam().objects, "--ranks", "32"});
    // Each half holds only its own objects' names.
    const CryptomatteFile a = CryptomatteFile::open(dir / "a.exr");
    const CryptomatteFile whole = CryptomatteFile::open(dir / "whole.exr");
    EXPECT_LT(a.type("CryptoObject").manifest->size(), whole.type("CryptoObject").manifest->size());
    const std::size_t ranks = whole.type("CryptoObject").rank_count();
    const CommandResult r = cli({"merge", (dir / "a.exr").string(), (dir / "b.exr").string(), "-o",
                                 (dir / "merged.exr").string(), "--beauty", (dir / "whole.exr").string(), "--ranks",
                                 std::to_string(ranks)});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(fmt::format("CryptoObject: joined from 2 inputs, {} ranks of 32, manifest embedded ({} names)",
                                     ranks, whole.type("CryptoObject").manifest->size())),
              std::string::npos)
        << r.out;
    std::string verdicts;
    EXPECT_LE(largest_difference(dir / "whole.exr", dir / "merged.exr", verdicts), 1e-6) << verdicts;
    const CryptomatteFile merged = CryptomatteFile::open(dir / "merged.exr");
    EXPECT_EQ(merged.types().size(), whole.types().size());
    EXPECT_EQ(merged.part_count(), 1);
}

// Tiles: the left and right of the frame, overlapping by 20 columns, rendered with --crop.
TEST_P(Scenes, TilesSplitByCropMergeIntoTheWholeRender) {
    TempDir dir;
    const std::string scene = GetParam().scene;
    render(scene, dir / "whole.exr");
    const Box display = CryptomatteFile::open(dir / "whole.exr").types().front().display_window;
    const int middle = display.width() / 2;
    render(scene, dir / "left.exr", {"--crop", fmt::format("0,0,{},{}", middle + 10, display.ymax)});
    render(scene, dir / "right.exr", {"--crop", fmt::format("{},0,{},{}", middle - 10, display.xmax, display.ymax)});
    const CommandResult r = cli({"merge", "--mode", "tiles", (dir / "left.exr").string(), (dir / "right.exr").string(),
                                 "-o", (dir / "merged.exr").string(), "--beauty", (dir / "whole.exr").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::string verdicts;
    EXPECT_EQ(largest_difference(dir / "whole.exr", dir / "merged.exr", verdicts), 0.0) << verdicts;  // copied, never added
    EXPECT_EQ(CryptomatteFile::open(dir / "merged.exr").types().front().data_window, display);
}

INSTANTIATE_TEST_SUITE_P(Bundled, Scenes,
                         ::testing::Values(Split{"assets", "chair*"}, Split{"dof", "toys:*"}, Split{"motion", "cars:*"},
                                           Split{"grass", "meadow:*"}),
                         [](const ::testing::TestParamInfo<Split>& info) { return info.param.scene; });

TEST(Merge, TilesThatDisagreeWhereTheyOverlapFailNamingThePixel) {
    TempDir dir;
    render("assets", dir / "left.exr", {"--crop", "0,0,170,179"});
    render("assets", dir / "held.exr", {"--holdout", "chair*"});
    const CommandResult r = cli({"merge", "--mode", "tiles", (dir / "left.exr").string(), (dir / "held.exr").string(),
                                 "-o", (dir / "merged.exr").string()});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("held.exr: CryptoObject: pixel ("), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(") holds other ranks than in " + (dir / "left.exr").string() +
                         ", where the tiles overlap; tiles must agree there (refused, nothing written)"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "merged.exr"));
}

TEST(Merge, ManifestsThatDisagreeAreRefusedNamingBothFiles) {
    TempDir dir;
    SyntheticExr a;
    a.with_metadata(manifest_of({"a"}));
    a.pixel = [](int, int) { return RankList{{kA, 1.0f}}; };
    write_exr(dir / "a.exr", a);
    SyntheticExr b = a;
    b.with_metadata("{\"a\":\"" + id_to_hex(kB) + "\"}");  // one name, another ID
    write_exr(dir / "b.exr", b);
    const CommandResult name = cli({"merge", (dir / "a.exr").string(), (dir / "b.exr").string(), "-o",
                                    (dir / "out.exr").string()});
    EXPECT_EQ(name.exit_code, 1);
    EXPECT_EQ(name.err, fmt::format("cryptomatte: error: {}: CryptoObject: the name \"a\" is {} here and {} in {}; "
                                    "the manifests disagree (refused, nothing written)\n",
                                    (dir / "b.exr").string(), id_to_hex(kB), id_to_hex(kA), (dir / "a.exr").string()));
    SyntheticExr c = a;
    c.with_metadata("{\"c\":\"" + id_to_hex(kA) + "\"}");  // one ID, another name
    write_exr(dir / "c.exr", c);
    const CommandResult id = cli({"merge", (dir / "a.exr").string(), (dir / "c.exr").string(), "-o",
                                  (dir / "out.exr").string()});
    EXPECT_EQ(id.exit_code, 1);
    EXPECT_NE(id.err.find(fmt::format("the ID {} is \"c\" here and \"a\" in {}", id_to_hex(kA), (dir / "a.exr").string())),
              std::string::npos)
        << id.err;
    SyntheticExr wide = a;
    wide.display = wide.data = Box{0, 0, 9, 5};
    write_exr(dir / "wide.exr", wide);
    const CommandResult window = cli({"merge", (dir / "a.exr").string(), (dir / "wide.exr").string(), "-o",
                                      (dir / "out.exr").string()});
    EXPECT_EQ(window.exit_code, 1);
    EXPECT_NE(window.err.find("wide.exr: CryptoObject: the display window 10x6 differs from"), std::string::npos)
        << window.err;
    const CommandResult one = cli({"merge", (dir / "a.exr").string(), "-o", (dir / "out.exr").string()});
    EXPECT_EQ(one.exit_code, 2) << one.err;
    EXPECT_FALSE(fs::exists(dir / "out.exr"));
}

TEST(Merge, ObjectsJoinPixelByPixelAndASequenceFrameByFrame) {
    TempDir dir;
    // Left half a in one render, right half b in the other, each with its background share.
    for (const char* frame : {"1001", "1002"}) {
        SyntheticExr left;
        left.with_metadata(manifest_of({"a"}));
        left.pixel = [](int x, int) { return x < 4 ? RankList{{kA, 0.75f}, {kBackgroundId, 0.25f}} : RankList{{kBackgroundId, 1.0f}}; };
        write_exr(dir / fmt::format("left.{}.exr", frame), left);
        SyntheticExr right;
        right.with_metadata(manifest_of({"b", "c"}));
        right.pixel = [](int x, int) {
            return x < 4 ? RankList{{kBackgroundId, 0.75f}, {kC, 0.25f}} : RankList{{kB, 0.625f}, {kBackgroundId, 0.375f}};
        };
        write_exr(dir / fmt::format("right.{}.exr", frame), right);
    }
    const CommandResult r = cli({"merge", (dir / "left.####.exr").string(), (dir / "right.####.exr").string(), "-o",
                                 (dir / "out.####.exr").string(), "--ranks", "2"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find((dir / "out.1002.exr").string() +
                         ": CryptoObject: joined from 2 inputs, 2 ranks of 6, manifest embedded (3 names); no "
                         "coverage dropped"),
              std::string::npos)
        << r.out;
    // Left: a 0.75 and c 0.25 fill the pixel, so the background (what they leave) is gone.
    // Right: b 0.625 and the background's 0.375.
    const CryptomatteFile out = CryptomatteFile::open(dir / "out.1001.exr");
    EXPECT_EQ(out.type("CryptoObject").manifest->size(), 3u);
    const FloatImage ranks = read_image(dir / "out.1001.exr");
    const auto at = [&](const char* channel, int x) {
        const auto c = std::find(ranks.channels.begin(), ranks.channels.end(), channel) - ranks.channels.begin();
        return ranks.plane(static_cast<std::size_t>(c))[ranks.index(x, 2)];
    };
    EXPECT_EQ(id_from_float(at("CryptoObject00.R", 1)), kA);
    EXPECT_EQ(at("CryptoObject00.G", 1), 0.75f);
    EXPECT_EQ(id_from_float(at("CryptoObject00.B", 1)), kC);
    EXPECT_EQ(at("CryptoObject00.A", 1), 0.25f);
    EXPECT_EQ(id_from_float(at("CryptoObject00.R", 6)), kB);
    EXPECT_EQ(at("CryptoObject00.G", 6), 0.625f);
    EXPECT_EQ(id_from_float(at("CryptoObject00.B", 6)), kBackgroundId);
    EXPECT_EQ(at("CryptoObject00.A", 6), 0.375f);
}

TEST(Merge, WhatCouldGoUnnoticedIsSaid) {
    TempDir dir;
    // Halves of 2 ranks each, joined at the default rank count (2): what no rank holds is reported.
    render("assets", dir / "a.exr", {"--holdout", "chair*", "--ranks", "2"});
    render("assets", dir / "b.exr", {"--holdout", "-chair*", "--ranks", "2"});
    const CommandResult r = cli({"merge", (dir / "a.exr").string(), (dir / "b.exr").string(), "-o",
                                 (dir / "merged.exr").string(), "-l", "CryptoObject"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("CryptoObject: joined from 2 inputs, 2 ranks, manifest embedded (7 names); dropped coverage "),
              std::string::npos)
        << r.out;
    // One file twice would add its coverage to itself.
    const CommandResult twice = cli({"merge", (dir / "a.exr").string(), (dir / "a.exr").string(), "-o",
                                     (dir / "twice.exr").string()});
    EXPECT_EQ(twice.exit_code, 1);
    EXPECT_NE(twice.err.find("a.exr: given twice: its coverage would be added to itself"), std::string::npos) << twice.err;
    // An input whose window is smaller misses its objects outside it; a beauty that is one tile.
    render("assets", dir / "left.exr", {"--crop", "0,0,170,179"});
    render("assets", dir / "right.exr", {"--crop", "150,0,319,179"});
    const CommandResult objects = cli({"merge", (dir / "a.exr").string(), (dir / "left.exr").string(), "-o",
                                       (dir / "o.exr").string(), "-l", "CryptoObject"});
    EXPECT_EQ(objects.exit_code, 0) << objects.err;
    EXPECT_NE(objects.err.find("left.exr: CryptoObject: its data window (0, 0) - (170, 179) is not the output's (0, 0) "
                               "- (319, 179): its objects are missing outside it"),
              std::string::npos)
        << objects.err;
    const CommandResult tiles = cli({"merge", "--mode", "tiles", (dir / "left.exr").string(),
                                     (dir / "right.exr").string(), "-o", (dir / "t.exr").string()});
    EXPECT_EQ(tiles.exit_code, 0) << tiles.err;
    EXPECT_NE(tiles.err.find("left.exr: the beauty's data window (0, 0) - (170, 179) is not the output's (0, 0) - "
                             "(319, 179): its channels are 0 outside it (--beauty gives another file)"),
              std::string::npos)
        << tiles.err;
    // A holdout that names no object of the scene would split nothing.
    const CommandResult typo = run_command(CRYPTOMATTE_RENDER, {(kScenes / "assets.json").string(), "-o",
                                                                 (dir / "typo.exr").string(), "-q", "--holdout", "-chiar*"});
    EXPECT_EQ(typo.exit_code, 1);
    EXPECT_NE(typo.err.find("--holdout: -chiar* matches no name in the manifest (no object of the scene)"),
              std::string::npos)
        << typo.err;
    EXPECT_FALSE(fs::exists(dir / "typo.exr"));
}
