// cryptomatte repack (cryptomatte/repack.h): one part, float ranks <Type>NN.RGBA sorted in every
// pixel, the manifest embedded or a sidecar, every other channel and attribute unchanged, and
// `cryptomatte diff IN OUT` as the proof.
#include "support/fixtures.h"
#include "support/run_command.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/diff.h>
#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/repack.h>
#include <cryptomatte/nodes/preview_node.h>

#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfHeader.h>
#include <ImfMultiPartInputFile.h>
#include <ImfStringAttribute.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

std::string file_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

std::size_t files_in(const fs::path& dir) {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++n;
    return n;
}

// One channel of an image read back, at (x, y).
float at(const FloatImage& image, const std::string& channel, int x, int y) {
    const auto c = std::find(image.channels.begin(), image.channels.end(), channel);
    if (c == image.channels.end()) throw std::runtime_error("no channel " + channel);
    return image.plane(static_cast<std::size_t>(c - image.channels.begin()))[image.index(x, y)];
}

std::map<std::string, Imf::PixelType> channel_types(const Imf::Header& header) {
    std::map<std::string, Imf::PixelType> types;
    for (auto c = header.channels().begin(); c != header.channels().end(); ++c) types[c.name()] = c.channel().type;
    return types;
}

// Three names in ranks out of order, one ID held twice, a tie, and an empty corner: each rank layer
// in a part of its own (as Nuke's split writes), an AOV and attributes beside.
SyntheticExr unsorted_parts() {
    SyntheticExr spec;
    spec.with_metadata(manifest_of({"a", "b", "c"}));
    spec.part_per_layer = true;
    spec.prefix_with_part_name = true;
    spec.pixel = [](int x, int y) -> RankList {
        if (y == 0) return {{kA, 0.2f}, {kB, 0.5f}, {kC, 0.3f}};        // unsorted
        if (y == 1) return {{kA, 0.1f}, {kB, 0.6f}, {kA, 0.3f}};        // kA twice
        if (y == 2) return {{kC, 0.5f}, {kA, 0.5f}};                    // a tie
        if (y == 3 && x == 0) return {};                               // nothing
        return {{kB, 0.75f}, {kBackgroundId, 0.25f}};                  // sorted, background ranked
    };
    spec.extra_channels = {"Z"};
    spec.extra_value = 0.125f;
    spec.attributes.push_back({"owner", "caf\xc3\xa9 pipeline"});
    return spec;
}

// The output's (id, coverage) of rank r at (x, y).
std::pair<Id, float> rank_at(const FloatImage& image, const std::string& type, int r, int x, int y) {
    const std::string layer = fmt::format("{}{:02d}.", type, r / 2);
    const char* id = r % 2 ? "B" : "R";
    const char* coverage = r % 2 ? "A" : "G";
    return {id_from_float(at(image, layer + id, x, y)), at(image, layer + coverage, x, y)};
}

}  // namespace

TEST(Repack, OnePartOfSortedFloatRanksAndEveryOtherChannelUnchanged) {
    TempDir dir;
    write_exr(dir / "in.exr", unsorted_parts());
    const std::string before = file_bytes(dir / "in.exr");
    ASSERT_EQ(Imf::MultiPartInputFile((dir / "in.exr").c_str()).parts(), 3);
    const CommandResult r = cli({"repack", (dir / "in.exr").string(), "-o", (dir / "out.exr").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Rows 0, 1 and 2 are out of order (or hold kA twice): 8 pixels each.
    EXPECT_EQ(r.out, (dir / "out.exr").string() +
                         ": CryptoObject: 6 ranks, 24 pixels reordered, manifest embedded (3 names)\n");
    EXPECT_EQ(file_bytes(dir / "in.exr"), before);

    const Imf::MultiPartInputFile out((dir / "out.exr").c_str());
    ASSERT_EQ(out.parts(), 1);
    const Imf::Header& h = out.header(0);
    std::map<std::string, Imf::PixelType> expected{{"Z", Imf::FLOAT},
                                                   {"CryptoObject.R", Imf::HALF},
                                                   {"CryptoObject.G", Imf::HALF},
                                                   {"CryptoObject.B", Imf::HALF}};
    for (int layer = 0; layer < 3; ++layer)
        for (const char* c : {"R", "G", "B", "A"}) expected[fmt::format("CryptoObject{:02d}.{}", layer, c)] = Imf::FLOAT;
    EXPECT_EQ(channel_types(h), expected);
    EXPECT_EQ(h.compression(), Imf::ZIP_COMPRESSION);
    ASSERT_NE(h.findTypedAttribute<Imf::StringAttribute>("owner"), nullptr);
    EXPECT_EQ(h.typedAttribute<Imf::StringAttribute>("owner").value(), "caf\xc3\xa9 pipeline");
    EXPECT_EQ(h.typedAttribute<Imf::StringAttribute>("cryptomatte/abc1234/name").value(), "CryptoObject");

    const FloatImage image = read_image(dir / "out.exr");
    const auto ranks = [&](int x, int y) {
        std::vector<std::pair<Id, float>> list;
        for (int k = 0; k < 6; ++k) list.push_back(rank_at(image, "CryptoObject", k, x, y));
        return list;
    };
    using L = std::vector<std::pair<Id, float>>;
    EXPECT_EQ(ranks(3, 0), (L{{kB, 0.5f}, {kC, 0.3f}, {kA, 0.2f}, {0, 0}, {0, 0}, {0, 0}}));
    EXPECT_EQ(ranks(3, 1), (L{{kB, 0.6f}, {kA, 0.1f + 0.3f}, {0, 0}, {0, 0}, {0, 0}, {0, 0}}));
    const Id small = std::min(kA, kC), large = std::max(kA, kC);  // ties go to the smaller ID
    EXPECT_EQ(ranks(3, 2), (L{{small, 0.5f}, {large, 0.5f}, {0, 0}, {0, 0}, {0, 0}, {0, 0}}));
    EXPECT_EQ(ranks(0, 3), (L(6, {0, 0.0f})));
    EXPECT_EQ(ranks(5, 4), (L{{kB, 0.75f}, {kBackgroundId, 0.25f}, {0, 0}, {0, 0}, {0, 0}, {0, 0}}));
    // The AOV and the preview, value for value.
    const FloatImage in = read_image(dir / "in.exr");
    for (const char* channel : {"Z", "CryptoObject.R", "CryptoObject.G", "CryptoObject.B"})
        for (int y = 0; y < 6; ++y)
            for (int x = 0; x < 8; ++x) EXPECT_EQ(at(image, channel, x, y), at(in, channel, x, y)) << channel;

    // The proof: every name's matte is the same, and only the rank order differs.
    const CommandResult d = cli({"diff", (dir / "in.exr").string(), (dir / "out.exr").string()});
    EXPECT_EQ(d.exit_code, 0) << d.out << d.err;
    EXPECT_NE(d.out.find("CryptoObject: pass, 0 of 3 names differ"), std::string::npos) << d.out;
    EXPECT_NE(d.out.find("unsorted ranks: 16 pixels / 0 pixels"), std::string::npos) << d.out;
}

TEST(Repack, TheArnoldTiledMultiTypeSampleReadsTheSame) {
    TempDir dir;
    const CommandResult r = cli({"repack", kMulti, "-o", (dir / "out.exr").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("crypto_object: 6 ranks, 0 pixels reordered, manifest embedded (407 names)"),
              std::string::npos)
        << r.out;
    const Imf::MultiPartInputFile out((dir / "out.exr").c_str());
    EXPECT_FALSE(out.header(0).hasTileDescription());  // scanlines, which every host reads
    const CommandResult d = cli({"diff", kMulti, (dir / "out.exr").string()});
    EXPECT_EQ(d.exit_code, 0) << d.out;
    for (const char* line : {"crypto_asset: pass, 0 of 2 names differ", "crypto_material: pass, 0 of 4 names differ",
                             "crypto_object: pass, 0 of 407 names differ"})
        EXPECT_NE(d.out.find(line), std::string::npos) << d.out;
    // The previews, half as they were, value for value.
    const FloatImage a = read_image(kMulti);
    const FloatImage b = read_image(dir / "out.exr");
    for (const char* channel : {"crypto_object.R", "crypto_object.G", "crypto_object.B"})
        for (int y = 0; y < 128; y += 7)
            for (int x = 0; x < 128; x += 5) ASSERT_EQ(at(a, channel, x, y), at(b, channel, x, y)) << channel;
    EXPECT_EQ(channel_types(out.header(0)).at("crypto_object.R"), Imf::HALF);
}

TEST(Repack, FewerRanksReportTheCoverageThatDiffFinds) {
    TempDir dir;
    const CryptomatteFile in = CryptomatteFile::open(kCornell);
    RepackOptions options;
    options.ranks = 2;
    const RepackResult result = repack(in, dir / "out.exr", options);
    ASSERT_EQ(result.types.size(), 1u);
    const RepackedType& t = result.types.front();
    EXPECT_EQ(t.ranks_in, 6u);
    EXPECT_EQ(t.ranks_out, 2u);
    EXPECT_EQ(t.reordered_pixels, unsorted_pixels(in, in.type("uCryptoWildcard")));
    EXPECT_EQ(t.reordered_pixels, 2672u);
    EXPECT_EQ(t.dropped_pixels, 26u);
    EXPECT_NEAR(t.dropped_coverage, 1.47279, 1e-5);

    const CryptomatteFile out = CryptomatteFile::open(dir / "out.exr");
    EXPECT_EQ(out.type("uCryptoWildcard").rank_count(), 2u);
    EXPECT_EQ(unsorted_pixels(out, out.type("uCryptoWildcard")), 0u);
    const DiffReport d = diff(in, out);
    double largest = 0.0;
    std::optional<std::pair<int, int>> where;
    double lost = 0.0;
    lost = d.types.front().totals.sum_a - d.types.front().totals.sum_b;
    for (const CoverageDiff& n : d.types.front().names) {
        if (n.max_abs > largest) {
            largest = n.max_abs;
            where = n.worst_pixel;
        }
    }
    // The largest difference diff finds is the most one name lost in one pixel, where it lost it.
    EXPECT_EQ(largest, t.dropped_id_max);
    EXPECT_EQ(where, t.dropped_id_max_at);
    EXPECT_NEAR(lost, t.dropped_coverage, 1e-4);  // sums of 518,400 pixels, in double
}

TEST(Repack, SidecarsAndNukeNames) {
    TempDir dir;
    SyntheticExr spec = unsorted_parts();
    spec.part_per_layer = false;
    spec.prefix_with_part_name = false;
    spec.type_name = "ViewLayer.CryptoObject";
    spec.with_metadata(manifest_of({"a", "b", "c"}));
    write_exr(dir / "in.exr", spec);
    const CommandResult r = cli({"repack", (dir / "in.exr").string(), "-o", (dir / "out.exr").string(), "--sidecar",
                                 "--nuke-names"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, fmt::format("{}: ViewLayer.CryptoObject as ViewLayer_CryptoObject: 6 ranks, 24 pixels reordered, "
                                 "manifest in {} (3 names)\n",
                                 (dir / "out.exr").string(), (dir / "out.ViewLayer_CryptoObject.json").string()));
    const CryptomatteFile out = CryptomatteFile::open(dir / "out.exr");
    ASSERT_EQ(out.types().size(), 1u);
    const CryptomatteType& t = out.types().front();
    EXPECT_EQ(t.name(), "ViewLayer_CryptoObject");
    EXPECT_NE(t.metadata.key, "abc1234");  // the key follows the new name
    EXPECT_EQ(t.metadata.key.size(), 7u);
    EXPECT_EQ(t.manifest_source, ManifestSource::Sidecar);
    EXPECT_EQ(t.metadata.manif_file, "out.ViewLayer_CryptoObject.json");
    EXPECT_EQ(t.manifest->size(), 3u);
    EXPECT_EQ(t.layout.rank_layers,
              (std::vector<std::string>{"ViewLayer_CryptoObject00", "ViewLayer_CryptoObject01", "ViewLayer_CryptoObject02"}));
    const Imf::MultiPartInputFile exr((dir / "out.exr").c_str());
    for (auto it = exr.header(0).begin(); it != exr.header(0).end(); ++it)
        EXPECT_EQ(std::string(it.name()).find("abc1234"), std::string::npos) << it.name();  // no stale metadata
    const CryptomatteFile in = CryptomatteFile::open(dir / "in.exr");
    for (const Id id : {kA, kB, kC}) {
        const FloatImage ma = compute_matte(in, in.types().front(), IdSet{id});
        const FloatImage mb = compute_matte(out, t, IdSet{id});
        ASSERT_EQ(ma.plane_size(), mb.plane_size());
        EXPECT_EQ(std::memcmp(ma.plane(0), mb.plane(0), ma.plane_size() * sizeof(float)), 0) << id;
    }
    EXPECT_EQ(nuke_layer_name("1st pass.crypto"), "_1st_pass_crypto");
}

TEST(Repack, PreviewDroppedOrMadeInTheGizmosPalette) {
    TempDir dir;
    write_exr(dir / "in.exr", unsorted_parts());
    ASSERT_EQ(cli({"repack", (dir / "in.exr").string(), "-o", (dir / "drop.exr").string(), "--preview", "drop"}).exit_code, 0);
    EXPECT_TRUE(CryptomatteFile::open(dir / "drop.exr").types().front().layout.preview.empty());
    ASSERT_EQ(cli({"repack", (dir / "in.exr").string(), "-o", (dir / "make.exr").string(), "--preview", "make"}).exit_code, 0);
    const FloatImage made = read_image(dir / "make.exr");
    // Row 0 sorted is b 0.5, c 0.3, a 0.2: the palette sums each ID's colour by its coverage.
    for (int c = 0; c < 3; ++c) {
        const float expected = preview_color(kB)[c] * 0.5f + preview_color(kC)[c] * 0.3f + preview_color(kA)[c] * 0.2f;
        EXPECT_EQ(at(made, std::string("CryptoObject.") + "RGB"[c], 2, 0), static_cast<float>(half(expected))) << c;
    }
    EXPECT_EQ(at(made, "CryptoObject.R", 0, 3), 0.0f);
    const CommandResult bad = cli({"repack", (dir / "in.exr").string(), "-o", (dir / "x.exr").string(), "--preview", "maybe"});
    EXPECT_EQ(bad.exit_code, 2) << bad.err;
}

TEST(Repack, EveryLosslessCompressionReadsBackTheSame) {
    TempDir dir;
    for (const char* compression : {"none", "rle", "zips", "zip", "piz"}) {
        const fs::path out = dir / fmt::format("{}.exr", compression);
        const CommandResult r = cli({"repack", kCornell, "-o", out.string(), "--compression", compression});
        ASSERT_EQ(r.exit_code, 0) << compression << r.err;
        EXPECT_EQ(CryptomatteFile::open(out).types().front().compression, compression);
        const CommandResult d = cli({"diff", kCornell, out.string()});
        EXPECT_EQ(d.exit_code, 0) << compression << d.out;
        EXPECT_NE(d.out.find("uCryptoWildcard: pass, 0 of 7 names differ"), std::string::npos) << d.out;
    }
}

TEST(Repack, RefusalsComeBeforeAnyWorkAndWriteNothing) {
    TempDir dir;
    const auto refused = [&](const SyntheticExr& spec, const std::vector<std::string>& extra, const std::string& text) {
        write_exr(dir / "in.exr", spec);
        std::vector<std::string> args{"repack", (dir / "in.exr").string(), "-o", (dir / "out.exr").string()};
        args.insert(args.end(), extra.begin(), extra.end());
        const CommandResult r = cli(args);
        EXPECT_EQ(r.exit_code, 1) << r.err;
        EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_EQ(files_in(dir.path()), 1u);  // the input alone: no output, no temporary
    };
    SyntheticExr half = unsorted_parts();
    half.rank_type = Imf::HALF;
    refused(half, {"--allow-half"}, "CryptoObject: rank channels are half float: their IDs are already lost");
    refused(unsorted_parts(), {"--compression", "dwaa"}, "compression 'dwaa' is lossy and would corrupt the IDs");
    refused(unsorted_parts(), {"--compression", "b44"}, "compression 'b44' is lossy");
    SyntheticExr lossy = unsorted_parts();
    lossy.part_per_layer = false;
    lossy.prefix_with_part_name = false;
    lossy.compression = Imf::DWAA_COMPRESSION;
    refused(lossy, {}, "rank channels are stored with lossy dwaa compression");
    SyntheticExr broken = unsorted_parts();
    broken.with_metadata("{\"a\":\"3f80");
    refused(broken, {}, "its manifest cannot be read");
    const CommandResult same = cli({"repack", (dir / "in.exr").string(), "-o", (dir / "in.exr").string()});
    EXPECT_EQ(same.exit_code, 1) << same.err;
    EXPECT_EQ(cli({"repack", (dir / "in.exr").string(), "-o", (dir / "out.exr").string(), "--ranks", "0"}).exit_code, 2);
}

TEST(Repack, ASequenceIsCheckedWholeBeforeAnyFrameIsWritten) {
    TempDir dir;
    write_exr(dir / "shot.1001.exr", unsorted_parts());
    SyntheticExr half = unsorted_parts();
    half.rank_type = Imf::HALF;
    write_exr(dir / "shot.1002.exr", half);
    const CommandResult r = cli({"repack", (dir / "shot.####.exr").string(), "-o", (dir / "out.####.exr").string(),
                                 "--allow-half"});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("shot.1002.exr: CryptoObject: rank channels are half float"), std::string::npos) << r.err;
    EXPECT_EQ(files_in(dir.path()), 2u);
    write_exr(dir / "shot.1002.exr", unsorted_parts());
    const CommandResult ok = cli({"repack", (dir / "shot.####.exr").string(), "-o", (dir / "out.####.exr").string()});
    ASSERT_EQ(ok.exit_code, 0) << ok.err;
    EXPECT_TRUE(fs::exists(dir / "out.1001.exr"));
    EXPECT_TRUE(fs::exists(dir / "out.1002.exr"));
}
