// Layer discovery, file opening, mattes and picking on synthetic files whose every
// rank is known, covering the layouts of INTEROP.md.
#include "exr/core_context.h"
#include "exr/exr_access.h"
#include "exr/part_headers.h"
#include "output/exr_layouts.h"
#include "support/fixtures.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/file.h>
#include <cryptomatte/frame.h>
#include <cryptomatte/image_io.h>
#include "layers.h"
#include <cryptomatte/lint.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/pick.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

const std::string kManifest = manifest_of({"a", "b", "c"});

// Left half: a 0.75 over b 0.25. Right half: b 1.0. Bottom row: c 0.5, background 0.5.
RankList standard_pixel(int x, int y) {
    if (y == 5) return {{kC, 0.5f}, {kBackgroundId, 0.5f}};
    if (x < 4) return {{kA, 0.75f}, {kB, 0.25f}};
    return {{kB, 1.0f}};
}

SyntheticExr standard() {
    SyntheticExr spec;
    spec.pixel = standard_pixel;
    spec.with_metadata(kManifest);
    return spec;
}

// The standard pixels in a data window of 8x6 at (10, 4), inside a 20x10 display window.
CryptomatteFile open_inset(const TempDir& dir) {
    SyntheticExr spec = standard();
    spec.display = {0, 0, 19, 9};
    spec.data = {10, 4, 17, 9};
    spec.pixel = [](int x, int y) { return standard_pixel(x - 10, y - 4); };
    write_exr(dir / "s.exr", spec);
    return CryptomatteFile::open(dir / "s.exr");
}

double matte_sum(const CryptomatteFile& file, const std::string& layer, const IdSet& set) {
    return compute_matte(file, file.type(layer), set).sum();
}

}  // namespace

TEST(Layers, SplitAtLastDot) {
    EXPECT_EQ(split_layer_channel("ViewLayer.CryptoObject00.r").first, "ViewLayer.CryptoObject00");
    EXPECT_EQ(split_layer_channel("ViewLayer.CryptoObject00.r").second, "r");
    EXPECT_EQ(split_layer_channel("R").first, "");
}

TEST(Layers, PreviewAndLookalikesAreNeverRanks) {
    PartChannels part{0, "", {}};
    for (const char* name : {"CryptoObject.R", "CryptoObject.G", "CryptoObject.B", "CryptoObject00.R",
                             "CryptoObject00.G", "CryptoObject00.B", "CryptoObject00.A",
                             "CryptoObject1.R", "CryptoObject001.R", "CryptoObjectX00.R",
                             "CryptoObject00.X", "xCryptoObject01.R"})
        part.channels.emplace_back(name, ChannelType::Float);
    const RankLayout layout = find_rank_layout({part}, "CryptoObject", "f.exr");
    ASSERT_EQ(layout.ranks.size(), 2u);
    EXPECT_EQ(layout.ranks[0].id.name, "CryptoObject00.R");
    EXPECT_EQ(layout.ranks[0].coverage.name, "CryptoObject00.G");
    EXPECT_EQ(layout.ranks[1].id.name, "CryptoObject00.B");
    EXPECT_EQ(layout.ranks[1].coverage.name, "CryptoObject00.A");
    EXPECT_EQ(layout.preview.size(), 3u);
}

TEST(Layers, MissingCoverageChannel) {
    PartChannels part{0, "", {{"T00.R", ChannelType::Float}, {"T00.G", ChannelType::Float},
                              {"T00.B", ChannelType::Float}, {"T01.R", ChannelType::Float},
                              {"T01.G", ChannelType::Float}}};
    EXPECT_EQ(error_text([&] { find_rank_layout({part}, "T", "f.exr"); }),
              "f.exr: T: rank layer T00 has no coverage channel for rank 1");
}

TEST(File, StandardLayout) {
    TempDir dir;
    write_exr(dir / "s.exr", standard());
    const auto file = CryptomatteFile::open(dir / "s.exr");
    ASSERT_EQ(file.types().size(), 1u);
    const CryptomatteType& t = file.type("");
    EXPECT_EQ(t.name(), "CryptoObject");
    EXPECT_EQ(t.metadata.key, "abc1234");
    EXPECT_EQ(t.rank_count(), 6u);
    EXPECT_EQ(t.layout.preview.size(), 3u);
    EXPECT_EQ(t.manifest_source, ManifestSource::Embedded);
    EXPECT_EQ(t.manifest->size(), 3u);
    EXPECT_EQ(t.compression, "zip");
    EXPECT_TRUE(t.warnings.empty());
    // 4x5 pixels of a at 0.75; b: 4x5 at 0.25 plus 4x5 at 1; c: 8 at 0.5.
    EXPECT_DOUBLE_EQ(matte_sum(file, "CryptoObject", {kA}), 15.0);
    EXPECT_DOUBLE_EQ(matte_sum(file, "CryptoObject", {kB}), 25.0);
    EXPECT_DOUBLE_EQ(matte_sum(file, "CryptoObject", {kC}), 4.0);
    EXPECT_DOUBLE_EQ(matte_sum(file, "CryptoObject", {kA, kB}), 40.0);
    EXPECT_DOUBLE_EQ(matte_sum(file, "CryptoObject", {}), 0.0);
    EXPECT_EQ(file.type("abc1234").name(), "CryptoObject");  // by key too
}

TEST(File, EverySuffixSpelling) {
    // Long suffixes in any case, as Fusion writes them.
    for (const auto& suffixes : {std::array<std::string, 4>{"r", "g", "b", "a"},
                                 std::array<std::string, 4>{"red", "green", "blue", "alpha"},
                                 std::array<std::string, 4>{"RED", "GREEN", "BLUE", "ALPHA"},
                                 std::array<std::string, 4>{"Red", "Green", "Blue", "Alpha"}}) {
        TempDir dir;
        SyntheticExr spec = standard();
        for (int c = 0; c < 4; ++c) spec.suffixes[c] = suffixes[c];
        write_exr(dir / "s.exr", spec);
        const auto file = CryptomatteFile::open(dir / "s.exr");
        EXPECT_EQ(file.type("").rank_count(), 6u) << suffixes[0];
        EXPECT_DOUBLE_EQ(matte_sum(file, "CryptoObject", {kB}), 25.0) << suffixes[0];
    }
}

TEST(Layers, NukeLegalisedNames) {
    // The gizmo's table of layer names Nuke rewrites (cryptomatte_utilities_tests.py).
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"custom.crypto", "custom_crypto"}, {"amp&rsand", "amp_rsand"},   {"per.od", "per_od"},
        {".per.od", "_per_od"},             {"numlast_123", ""},         {"123_numfirst", "_123_numfirst"},
        {"123_numfirst.", "_123_numfirst_"}, {"num_123_middle", ""},
    };
    for (const auto& [name, legal] : cases) {
        const auto names = nuke_layer_names(name);
        EXPECT_EQ(names, legal.empty() ? std::vector<std::string>{} : std::vector<std::string>{legal}) << name;
    }
    // A UTF-8 character is one '_' as the Python 3 gizmo legalises it, one per byte in older hosts.
    EXPECT_EQ(nuke_layer_names("Крипто"), (std::vector<std::string>{"______", "____________"}));
}

TEST(File, TypesWhoseLayersNukeRenamedAreFound) {
    // Nuke wrote a Blender render again: the metadata still names "custom.crypto", the
    // channels are custom_crypto00.red and on.
    for (const auto& [name, legal] : std::vector<std::pair<std::string, std::string>>{
             {"custom.crypto", "custom_crypto"}, {"amp&rsand", "amp_rsand"}, {"per.od", "per_od"},
             {".per.od", "_per_od"}, {"123_numfirst", "_123_numfirst"}, {"123_numfirst.", "_123_numfirst_"}}) {
        SCOPED_TRACE(name);
        TempDir dir;
        SyntheticExr spec = standard();
        spec.attributes.clear();
        spec.type_name = legal;
        spec.suffixes[0] = "red", spec.suffixes[1] = "green", spec.suffixes[2] = "blue", spec.suffixes[3] = "alpha";
        spec.type_name = name;
        spec.with_metadata(kManifest);
        spec.type_name = legal;
        write_exr(dir / "s.exr", spec);
        const auto file = CryptomatteFile::open(dir / "s.exr");
        const CryptomatteType& type = file.type(name);
        EXPECT_EQ(type.rank_count(), 6u);
        EXPECT_EQ(type.layout.rank_layers.front(), legal + "00");
        EXPECT_EQ(type.layout.ranks.front().id.name, legal + "00.red");
        EXPECT_DOUBLE_EQ(matte_sum(file, name, {kB}), 25.0);
    }
    // Neither form there: the error names both.
    TempDir dir;
    SyntheticExr spec = standard();
    spec.attributes.clear();
    spec.type_name = "custom.crypto";
    spec.with_metadata(kManifest);
    spec.type_name = "elsewhere";
    write_exr(dir / "s.exr", spec);
    EXPECT_EQ(error_text([&] { CryptomatteFile::open(dir / "s.exr").type("custom.crypto"); }),
              (dir / "s.exr").string() +
                  ": custom.crypto: no rank channels (custom.crypto00.R or custom_crypto00.R, ...) found");
}

TEST(File, DottedLayerNameAndOddRankCount) {
    TempDir dir;
    SyntheticExr spec;
    spec.type_name = "ViewLayer.CryptoObject";
    spec.rank_count = 3;
    spec.pixel = standard_pixel;
    spec.with_metadata(kManifest);
    write_exr(dir / "s.exr", spec);
    const auto file = CryptomatteFile::open(dir / "s.exr");
    const CryptomatteType& t = file.type("ViewLayer.CryptoObject");
    EXPECT_EQ(t.rank_count(), 3u);
    EXPECT_EQ(t.layout.ranks[2].id.name, "ViewLayer.CryptoObject01.R");
    EXPECT_DOUBLE_EQ(matte_sum(file, "ViewLayer.CryptoObject", {kA}), 15.0);
}

TEST(File, ManyRanks) {
    for (int ranks : {16, 30}) {
        TempDir dir;
        SyntheticExr spec;
        spec.rank_count = ranks;
        // Rank r holds ID "nR" with coverage 1/ranks; the deepest rank must count too.
        spec.pixel = [ranks](int, int) {
            RankList list;
            for (int r = 0; r < ranks; ++r)
                list.emplace_back(id_from_name("n" + std::to_string(r)), 1.0f / ranks);
            return list;
        };
        spec.with_metadata("");
        write_exr(dir / "s.exr", spec);
        const auto file = CryptomatteFile::open(dir / "s.exr");
        EXPECT_EQ(file.type("").rank_count(), static_cast<std::size_t>(ranks));
        const Id deepest = id_from_name("n" + std::to_string(ranks - 1));
        EXPECT_NEAR(matte_sum(file, "CryptoObject", {deepest}), 48.0 / ranks, 1e-5);
    }
}

TEST(File, MissingRankLayer) {
    TempDir dir;
    SyntheticExr spec = standard();
    spec.skip_layers = {1};
    write_exr(dir / "s.exr", spec);
    const auto file = CryptomatteFile::open(dir / "s.exr");
    EXPECT_FALSE(file.types()[0].usable());
    EXPECT_EQ(error_text([&] { file.type(""); }),
              (dir / "s.exr").string() +
                  ": CryptoObject: rank layer CryptoObject01 is missing (found CryptoObject02)");
}

TEST(File, HalfRanksNeedOptIn) {
    TempDir dir;
    SyntheticExr spec = standard();
    spec.rank_type = Imf::HALF;
    write_exr(dir / "s.exr", spec);
    EXPECT_EQ(error_text([&] { CryptomatteFile::open(dir / "s.exr").type(""); }),
              (dir / "s.exr").string() +
                  ": CryptoObject: rank channels are half float, so IDs cannot be matched exactly; "
                  "allow half ranks explicitly to decode them anyway");
    OpenOptions options;
    options.allow_half_ranks = true;
    const auto file = CryptomatteFile::open(dir / "s.exr", options);
    ASSERT_TRUE(file.type("").usable());
    ASSERT_EQ(file.type("").warnings.size(), 1u);
    // Half cannot hold the ID bits: the named matte no longer matches.
    EXPECT_DOUBLE_EQ(matte_sum(file, "", {kA}), 0.0);
}

TEST(File, DataWindowInsideDisplayWindow) {
    TempDir dir;
    const auto file = open_inset(dir);
    const CryptomatteType& t = file.type("");
    const FloatImage matte = compute_matte(file, t, {kA});
    EXPECT_EQ(matte.window, (Box{0, 0, 19, 9}));
    EXPECT_DOUBLE_EQ(matte.sum(), 15.0);
    EXPECT_FLOAT_EQ(matte.at(10, 4), 0.75f);
    EXPECT_FLOAT_EQ(matte.at(9, 4), 0.0f);
    EXPECT_FLOAT_EQ(matte.at(0, 0), 0.0f);
    // A region asks for part of it only.
    const FloatImage part = compute_matte(file, t, {kA}, {}, Box{8, 3, 11, 5});
    EXPECT_EQ(part.window.width(), 4);
    EXPECT_DOUBLE_EQ(part.sum(), 4 * 0.75);

    const PickResult inside = pick(file, t, 10, 4);
    EXPECT_TRUE(inside.inside_data_window);
    ASSERT_EQ(inside.ranks.size(), 6u);
    EXPECT_EQ(inside.ranks[0].id, kA);
    EXPECT_FLOAT_EQ(inside.ranks[0].coverage, 0.75f);
    EXPECT_EQ(inside.ranks[0].names, std::vector<std::string>{"a"});
    EXPECT_EQ(inside.ranks[1].id, kB);
    EXPECT_EQ(inside.ranks[2].id, kBackgroundId);
    const PickResult outside = pick(file, t, 2, 2);
    EXPECT_TRUE(outside.inside_display_window);
    EXPECT_FALSE(outside.inside_data_window);
    EXPECT_TRUE(outside.ranks.empty());
    EXPECT_EQ(nuke_to_display_y(t.display_window, 0), 9);
}

TEST(File, TiledPartPerLayerWithPrefixedChannels) {
    TempDir dir;
    SyntheticExr spec = standard();
    spec.tiled = true;
    spec.part_per_layer = true;
    spec.prefix_with_part_name = true;
    write_exr(dir / "s.exr", spec);
    const auto file = CryptomatteFile::open(dir / "s.exr");
    EXPECT_EQ(file.part_count(), 3);
    const CryptomatteType& t = file.type("");
    EXPECT_EQ(t.rank_count(), 6u);
    EXPECT_EQ(t.layout.ranks[4].id.part, 2);
    EXPECT_EQ(t.layout.ranks[4].id.name, "CryptoObject02.CryptoObject02.R");
    EXPECT_DOUBLE_EQ(matte_sum(file, "", {kB}), 25.0);
    EXPECT_DOUBLE_EQ(matte_sum(file, "", {kBackgroundId}), 4.0);
    EXPECT_EQ(pick(file, t, 5, 0).ranks[0].id, kB);
}

TEST(File, NukePrefixAndUnsupportedHash) {
    TempDir dir;
    SyntheticExr spec;
    spec.pixel = standard_pixel;
    spec.with_metadata(kManifest, "abc1234", "exr/cryptomatte/");
    spec.attributes.emplace_back("cryptomatte/bad0000/name", "Other");
    spec.attributes.emplace_back("cryptomatte/bad0000/hash", "md5");
    spec.attributes.emplace_back("cryptomatte/bad0000/conversion", "uint32_to_float32");
    write_exr(dir / "s.exr", spec);
    const auto file = CryptomatteFile::open(dir / "s.exr");
    ASSERT_EQ(file.types().size(), 2u);
    EXPECT_EQ(file.type("CryptoObject").metadata.prefix, "exr/cryptomatte/");
    EXPECT_DOUBLE_EQ(matte_sum(file, "CryptoObject", {kA}), 15.0);
    EXPECT_EQ(error_text([&] { file.type("Other"); }),
              (dir / "s.exr").string() +
                  ": Other: unsupported hash 'md5' (only 'MurmurHash3_32' is defined)");
    EXPECT_EQ(error_text([&] { file.type(""); }),
              (dir / "s.exr").string() +
                  ": the file holds 2 Cryptomatte types; choose one of: CryptoObject, Other");
    EXPECT_EQ(error_text([&] { file.type("Nope"); }),
              (dir / "s.exr").string() + ": Nope: no such Cryptomatte type; available: CryptoObject, Other");
}

TEST(File, UnsupportedConversionAndLongKeysAreSaidPlainly) {
    TempDir dir;
    SyntheticExr spec;
    spec.pixel = standard_pixel;
    spec.with_metadata(kManifest, "abc1234567");  // a key over 7 characters still works
    spec.attributes.emplace_back("cryptomatte/bad0000/name", "Other");
    spec.attributes.emplace_back("cryptomatte/bad0000/hash", "MurmurHash3_32");
    spec.attributes.emplace_back("cryptomatte/bad0000/conversion", "uint32_to_float16");
    spec.attributes.emplace_back("cryptomatte/bad1111/name", "Bare");
    spec.attributes.emplace_back("cryptomatte/bad1111/hash", "MurmurHash3_32");
    write_exr(dir / "s.exr", spec);
    const auto file = CryptomatteFile::open(dir / "s.exr");
    ASSERT_EQ(file.types().size(), 3u);
    EXPECT_EQ(file.type("CryptoObject").metadata.key, "abc1234567");
    EXPECT_DOUBLE_EQ(matte_sum(file, "CryptoObject", {kA}), 15.0);
    ASSERT_EQ(file.warnings().size(), 1u);
    EXPECT_EQ(file.warnings()[0].message, "metadata key 'abc1234567' is longer than 7 characters");
    EXPECT_EQ(error_text([&] { file.type("Other"); }),
              (dir / "s.exr").string() +
                  ": Other: unsupported conversion 'uint32_to_float16' (only 'uint32_to_float32' is defined)");
    EXPECT_EQ(error_text([&] { file.type("Bare"); }),
              (dir / "s.exr").string() + ": Bare: no conversion given (expected 'uint32_to_float32')");
}

TEST(File, ManyMattesInOnePassEqualSingleMattes) {
    TempDir dir;
    write_exr(dir / "s.exr", standard());
    const auto file = CryptomatteFile::open(dir / "s.exr");
    const CryptomatteType& t = file.type("");
    const std::vector<IdSet> sets = {{kA}, {kB}, {kC}, {kA, kC}, {kB}};
    const FloatImage all = compute_mattes(file, t, sets, {}, {"a", "b", "c", "ac", "b2"}, std::nullopt, 2);
    ASSERT_EQ(all.channels.size(), 5u);
    for (std::size_t c = 0; c < sets.size(); ++c) {
        const FloatImage one = compute_matte(file, t, sets[c]);
        EXPECT_EQ(std::vector<float>(all.plane(c), all.plane(c) + all.plane_size()), one.pixels) << c;
    }
}

TEST(File, ClampOnlyWhenAsked) {
    TempDir dir;
    SyntheticExr spec;
    spec.pixel = [](int, int) { return RankList{{kA, 0.8f}, {kB, 0.6f}}; };  // sums to 1.4
    spec.with_metadata(kManifest);
    write_exr(dir / "s.exr", spec);
    const auto file = CryptomatteFile::open(dir / "s.exr");
    EXPECT_FLOAT_EQ(compute_matte(file, file.type(""), {kA, kB}).at(0, 0), 1.4f);
    MatteOptions clamp;
    clamp.clamp = true;
    EXPECT_FLOAT_EQ(compute_matte(file, file.type(""), {kA, kB}, clamp).at(0, 0), 1.0f);
}

TEST(File, OpenErrors) {
    TempDir dir;
    EXPECT_EQ(error_text([&] { CryptomatteFile::open(dir / "missing.exr"); }),
              (dir / "missing.exr").string() + ": no such file");
    EXPECT_EQ(error_text([&] { CryptomatteFile::open(dir.path()); }),
              dir.path().string() + ": is a directory, not an EXR file");
    std::ofstream(dir / "text.exr") << "this is not an image";
    EXPECT_EQ(error_text([&] { CryptomatteFile::open(dir / "text.exr"); }),
              (dir / "text.exr").string() + ": not an OpenEXR file");
    SyntheticExr plain;
    plain.rank_count = 0;  // no rank channels either: just an image
    plain.extra_channels = {"R", "G", "B"};
    write_exr(dir / "plain.exr", plain);
    EXPECT_EQ(error_text([&] { CryptomatteFile::open(dir / "plain.exr"); }),
              (dir / "plain.exr").string() +
                  ": no Cryptomatte metadata (cryptomatte/<key>/name) in any part");
    // A truncated file fails cleanly, at open or at decode.
    write_exr(dir / "full.exr", standard());
    {
        std::ifstream in(dir / "full.exr", std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), {});
        std::ofstream(dir / "cut.exr", std::ios::binary) << bytes.substr(0, bytes.size() - 40);
    }
    const std::string cut = error_text([&] {
        const auto file = CryptomatteFile::open(dir / "cut.exr");
        compute_matte(file, file.type(""), {kA});
    });
    EXPECT_EQ(cut.rfind((dir / "cut.exr").string() + ": ", 0), 0u) << cut;
}

TEST(File, LossyCompressionWarns) {
    TempDir dir;
    SyntheticExr spec = standard();
    spec.compression = Imf::DWAA_COMPRESSION;
    write_exr(dir / "s.exr", spec);
    const auto file = CryptomatteFile::open(dir / "s.exr");
    ASSERT_EQ(file.type("").warnings.size(), 1u);
    EXPECT_EQ(file.type("").warnings[0].message,
              "rank channels use lossy dwaa compression, which corrupts IDs");
    EXPECT_EQ(file.type("").warnings[0].code, "lossy-compression");
    // lint reports the same warning once, as an error.
    const std::vector<Finding> findings = lint_file(file, {}, 1);
    std::vector<const Finding*> lossy;
    for (const Finding& f : findings)
        if (f.message.find("lossy") != std::string::npos) lossy.push_back(&f);
    ASSERT_EQ(lossy.size(), 1u);
    EXPECT_EQ(lossy[0]->severity, Severity::Error);
    EXPECT_EQ(lossy[0]->code, "lossy-compression");
    EXPECT_EQ(lossy[0]->type, "CryptoObject");
}

TEST(File, LossyCompressionInAnyPartWarns) {
    // One part per rank layer: only the second, CryptoObject01, is DWAA.
    TempDir dir;
    SyntheticExr spec = standard();
    spec.part_per_layer = true;
    spec.part_compressions = {Imf::ZIP_COMPRESSION, Imf::DWAA_COMPRESSION, Imf::ZIP_COMPRESSION};
    write_exr(dir / "s.exr", spec);
    const auto file = CryptomatteFile::open(dir / "s.exr");
    EXPECT_EQ(file.type("").compression, "zip");
    ASSERT_EQ(file.type("").warnings.size(), 1u);
    EXPECT_EQ(file.type("").warnings[0].message,
              "rank channels use lossy dwaa compression, which corrupts IDs");
}

TEST(File, RanksInMemoryGiveTheSameMattes) {
    TempDir dir;
    const auto file = open_inset(dir);
    const CryptomatteType& t = file.type("");
    const RankImage ranks = read_ranks(file, t);
    EXPECT_EQ(ranks.window(), (Box{10, 4, 17, 9}));
    EXPECT_EQ(ranks.rank_count(), 6u);
    EXPECT_EQ(ranks.id_at(10, 4, 0), kA);
    EXPECT_FLOAT_EQ(ranks.coverage_at(10, 4, 1), 0.25f);
    EXPECT_EQ(ranks.id_at(17, 9, 0), kC);
    const std::vector<IdSet> sets = {{kA}, {kB, kC}};
    const FloatImage from_file = compute_mattes(file, t, sets);
    const FloatImage from_memory = compute_mattes(ranks, sets);
    EXPECT_EQ(from_memory.window, from_file.window);
    EXPECT_EQ(from_memory.pixels, from_file.pixels);
    // A region read only holds that region.
    const Box region{12, 5, 13, 6};
    EXPECT_EQ(read_ranks(file, t, region).plane_size(), 4u);
}

TEST(File, OpenFromMemoryReadsHeadersAndPixels) {
    TempDir dir;
    write_exr(dir / "s.exr", standard());
    std::ifstream in(dir / "s.exr", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const auto file = CryptomatteFile::open_memory(bytes, "memory.exr");
    EXPECT_EQ(file.type("").rank_count(), 6u);
    EXPECT_DOUBLE_EQ(matte_sum(file, "CryptoObject", {kB}), 25.0);
    EXPECT_EQ(pick(file, file.type(""), 5, 0).ranks[0].id, kB);
    EXPECT_EQ(error_text([] { CryptomatteFile::open_memory("nope", "m.exr"); }), "m.exr: not an OpenEXR file");
    const std::string cut = error_text([&] { CryptomatteFile::open_memory(bytes.substr(0, 100), "m.exr"); });
    EXPECT_EQ(cut.rfind("m.exr: ", 0), 0u) << cut;
}

TEST(File, StreamedMattesMatchTheInMemoryPath) {
    // Objects that come and go between rows and blocks, ID 0 in a set, and a set of several
    // names: the streamed pass clears only the rows a block touched, and must still agree
    // with summing a decoded RankImage (no streaming, no clearing) exactly.
    TempDir dir;
    SyntheticExr spec = standard();
    spec.display = {0, 0, 30, 299};
    spec.data = {0, 3, 30, 290};
    spec.pixel = [](int x, int y) {
        const Id ids[] = {kA, kB, kC};
        RankList ranks;
        // ID 0 only at the start of every third row: a row whose first ID is selected.
        ranks.emplace_back(x < 5 && y % 3 == 0 ? Id{0} : ids[(x / 4 + y / 9) % 3], 0.5f);
        for (int r = 1; r < 3; ++r) ranks.emplace_back(ids[(x / 4 + y / 9 + r) % 3], 0.1f + 0.05f * float(r + (x + y) % 5));
        return ranks;
    };
    spec.rank_count = 3;  // no ID 0 in later ranks either
    write_exr(dir / "s.exr", spec);
    const auto file = CryptomatteFile::open(dir / "s.exr");
    const CryptomatteType& t = file.type("");
    const std::vector<IdSet> sets = {{kA}, {kB}, {0}, {kA, kC}, {}};
    for (const bool clamp : {false, true}) {
        MatteOptions options;
        options.clamp = clamp;
        const FloatImage streamed = compute_mattes(file, t, sets, options);
        const FloatImage in_memory = compute_mattes(read_ranks(file, t, t.data_window).cropped(t.display_window), sets, options);
        ASSERT_EQ(streamed.window, in_memory.window);
        EXPECT_EQ(streamed.pixels, in_memory.pixels);
        double sum = 0;
        for (float v : streamed.pixels) sum += v;
        EXPECT_GT(sum, 1000.0);
    }
}

TEST(File, StreamedMattesAndStreamedWrites) {
    TempDir dir;
    SyntheticExr spec = standard();
    spec.display = {0, 0, 19, 199};
    spec.data = {10, 70, 17, 150};  // rows above and below the data window stream as zeros
    spec.pixel = [](int x, int y) { return standard_pixel(x - 10, (y - 70) % 5); };
    write_exr(dir / "s.exr", spec);
    const auto file = CryptomatteFile::open(dir / "s.exr");
    const CryptomatteType& t = file.type("");
    const std::vector<IdSet> sets = {{kA}, {kB}, {kC}};
    const std::vector<std::string> names = {"a", "b", "c"};
    const FloatImage whole = compute_mattes(file, t, sets, {}, names);
    int next_row = 0;
    ExrStreamWriter writer(dir / "streamed.exr", t.display_window, t.display_window, names, {});
    stream_mattes(file, t, sets, {}, names, [&](const FloatImage& block) {
        EXPECT_EQ(block.window.ymin, next_row);
        next_row = block.window.ymax + 1;
        for (std::size_t c = 0; c < 3; ++c)
            for (int y = block.window.ymin; y <= block.window.ymax; ++y)
                for (int x = 0; x <= 19; ++x) ASSERT_EQ(block.at(x, y, c), whole.at(x, y, c)) << x << "," << y;
        writer.write(block);
    });
    EXPECT_EQ(next_row, 200);
    writer.commit();
    const FloatImage back = read_image(dir / "streamed.exr");
    EXPECT_EQ(back.channels, names);
    EXPECT_EQ(back.pixels, whole.pixels);
    {
        ExrStreamWriter abandoned(dir / "abandoned.exr", t.display_window, t.display_window, names, {});
    }
    EXPECT_FALSE(fs::exists(dir / "abandoned.exr"));
    EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 2);
}

// CryptoObject (Blender, Karma), crypto_object (Arnold), ViewLayer.CryptoObject (Blender
// multilayer): the exact name first, else the one type that matches loosely.
TEST(File, TypeNamesAcrossRenderers) {
    TempDir dir;
    SyntheticExr spec;
    spec.type_name = "ViewLayer.CryptoObject";
    spec.with_metadata(R"({"a": "3f800000"})");
    for (const auto& [key, name] : {std::pair{"bad0000", "ViewLayer.CryptoMaterial"}, std::pair{"bad0001", "Other.CryptoMaterial"}}) {
        spec.attributes.emplace_back(fmt::format("cryptomatte/{}/name", key), name);
        spec.attributes.emplace_back(fmt::format("cryptomatte/{}/hash", key), "md5");
        spec.attributes.emplace_back(fmt::format("cryptomatte/{}/conversion", key), "uint32_to_float32");
    }
    const std::string path = (dir / "s.exr").string();
    write_exr(path, spec);
    const auto file = CryptomatteFile::open(path);
    for (const char* asked : {"ViewLayer.CryptoObject", "CryptoObject", "crypto_object", "cryptoobject",
                              "viewlayer_cryptoobject", "object", "cryptomatte_object", "Object"})
        EXPECT_EQ(file.type(asked).name(), "ViewLayer.CryptoObject") << asked;
    // "material" is as ambiguous as crypto_material.
    EXPECT_EQ(error_text([&] { file.type("material"); }),
              path + ": material: matches several types: did you mean ViewLayer.CryptoMaterial or "
                     "Other.CryptoMaterial?");
    // Exact names first: this one is found (and is unusable), not reported as ambiguous.
    EXPECT_EQ(error_text([&] { file.type("Other.CryptoMaterial"); }),
              path + ": Other.CryptoMaterial: unsupported hash 'md5' (only 'MurmurHash3_32' is defined)");
    EXPECT_EQ(error_text([&] { file.type("crypto_material"); }),
              path + ": crypto_material: matches several types: did you mean ViewLayer.CryptoMaterial or "
                     "Other.CryptoMaterial?");
    EXPECT_EQ(error_text([&] { file.type("CryptoObjct"); }),
              path + ": CryptoObjct: no such Cryptomatte type; did you mean ViewLayer.CryptoObject?");
    EXPECT_THROW(file.type("CryptoObjct"), UnknownType);
    // Frame::cryptomatte looks up the same way.
    const Frame frame = load_frame(file);
    EXPECT_EQ(frame.cryptomatte("crypto_object").name, "ViewLayer.CryptoObject");
}

TEST(File, FindTypeIsExactAndNeverThrows) {
    const CryptomatteFile file = CryptomatteFile::open(kMulti);
    ASSERT_NE(file.find_type("crypto_object"), nullptr);
    EXPECT_EQ(file.find_type("crypto_object")->name(), "crypto_object");
    EXPECT_EQ(file.find_type(file.type("crypto_asset").metadata.key), &file.type("crypto_asset"));
    // type() finds "asset" loosely; find_type does not, and says nothing.
    EXPECT_EQ(file.type("asset").name(), "crypto_asset");
    EXPECT_EQ(file.find_type("asset"), nullptr);
    EXPECT_EQ(file.find_type(""), nullptr);
}

// The headers are read once, by OpenEXRCore when it can: what it reads must be what OpenEXR's
// own reader reads, part by part, on the real layouts (Arnold's tiled multi-type file, a
// sidecar file, UTF-8 names) and the synthetic ones (a part per layer, tiles, AOVs).
void expect_same_headers(const fs::path& path) {
    SCOPED_TRACE(path.string());
    const auto core = detail::read_file_headers(detail::CoreReadContext::open(path), detail::check_exr_file(path));
    const auto imf = detail::read_file_headers(detail::open_exr(path));
    ASSERT_TRUE(core);
    ASSERT_EQ(core->parts.size(), imf->parts.size());
    for (std::size_t p = 0; p < core->parts.size(); ++p) {
        const detail::PartHeader& a = core->parts[p];
        const detail::PartHeader& b = imf->parts[p];
        EXPECT_EQ(a.name, b.name);
        EXPECT_EQ(a.data_window, b.data_window);
        EXPECT_EQ(a.display_window, b.display_window);
        EXPECT_EQ(a.compression, b.compression);
        EXPECT_EQ(a.image, b.image);
        ASSERT_EQ(a.channels.size(), b.channels.size());
        for (std::size_t c = 0; c < a.channels.size(); ++c) {
            EXPECT_EQ(a.channels[c].name, b.channels[c].name);
            EXPECT_EQ(a.channels[c].type, b.channels[c].type);
            EXPECT_EQ(a.channels[c].x_sampling, b.channels[c].x_sampling);
            EXPECT_EQ(a.channels[c].y_sampling, b.channels[c].y_sampling);
        }
        ASSERT_EQ(a.strings.size(), b.strings.size());
        for (std::size_t i = 0; i < a.strings.size(); ++i) EXPECT_EQ(a.strings[i], b.strings[i]) << i;
    }
}

TEST(FileHeaders, OpenExrCoreReadsWhatOpenExrReads) {
    for (const char* sample : {"multichannel.exr", "sidecar_manifest.exr", "special_chars.exr",
                               "cornellBox_CryptoWildcard.0001.exr"})
        expect_same_headers(kSamples / sample);
    TempDir dir;
    SyntheticExr parts = standard();
    parts.part_per_layer = true;
    parts.prefix_with_part_name = true;
    write_exr(dir.path() / "parts.exr", parts);
    expect_same_headers(dir.path() / "parts.exr");
    SyntheticExr tiled = standard();
    tiled.tiled = true;
    tiled.extra_channels = {"R", "G", "B", "A", "Z"};
    tiled.attributes = {{"Software", "Arnold 7"}, {"owner", "caf\xc3\xa9"}};
    tiled.data = {1, 1, 6, 4};
    write_exr(dir.path() / "tiled.exr", tiled);
    expect_same_headers(dir.path() / "tiled.exr");
}

TEST(FileHeaders, TheManifestTextIsKeptOnlyWhenNotParsed) {
    TempDir dir;
    write_exr(dir.path() / "a.exr", standard());
    const CryptomatteFile parsed = CryptomatteFile::open(dir.path() / "a.exr");
    EXPECT_EQ(parsed.types().front().manifest->size(), 3u);
    EXPECT_FALSE(parsed.types().front().metadata.manifest);  // parsed, not kept twice
    OpenOptions raw;
    raw.load_manifests = false;
    const CryptomatteFile text = CryptomatteFile::open(dir.path() / "a.exr", raw);
    ASSERT_TRUE(text.types().front().metadata.manifest);
    EXPECT_EQ(*text.types().front().metadata.manifest, kManifest);
    EXPECT_EQ(text.types().front().manifest_source, ManifestSource::None);
}
