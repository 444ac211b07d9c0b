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
#include <ImfFrameBuffer.h>
#include <ImfMultiPartInputFile.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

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

Box to_box_of(const Imath::Box2i& b) { return Box{b.min.x, b.min.y, b.max.x, b.max.y}; }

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

namespace {

// A channel of a hand-made part: its name, type and a value per pixel.
struct PartChannel {
    std::string name;
    Imf::PixelType type;
    std::function<float(int x, int y)> value;
};

struct Part {
    std::string name;
    Box window;
    std::vector<PartChannel> channels;
    std::vector<std::pair<std::string, std::string>> attributes;
};

// Parts as a render farm's compositing step might join them: each over its own window.
void write_parts(const fs::path& path, const std::vector<Part>& parts, const Box& display) {
    std::vector<Imf::Header> headers;
    for (const Part& p : parts) {
        Imf::Header h(Imath::Box2i({display.xmin, display.ymin}, {display.xmax, display.ymax}),
                      Imath::Box2i({p.window.xmin, p.window.ymin}, {p.window.xmax, p.window.ymax}));
        h.setName(p.name);
        h.setType(Imf::SCANLINEIMAGE);
        h.compression() = Imf::ZIP_COMPRESSION;
        for (const PartChannel& c : p.channels) h.channels().insert(c.name, Imf::Channel(c.type));
        for (const auto& [k, v] : p.attributes) h.insert(k, Imf::StringAttribute(v));
        headers.push_back(h);
    }
    Imf::MultiPartOutputFile out(path.c_str(), headers.data(), static_cast<int>(headers.size()));
    for (std::size_t i = 0; i < parts.size(); ++i) {
        const Part& p = parts[i];
        const auto w = static_cast<std::size_t>(p.window.width()), h = static_cast<std::size_t>(p.window.height());
        std::vector<std::vector<float>> floats;
        std::vector<std::vector<half>> halves;
        Imf::FrameBuffer frame;
        for (const PartChannel& c : p.channels) {
            std::vector<float> v(w * h);
            for (int y = p.window.ymin; y <= p.window.ymax; ++y)
                for (int x = p.window.xmin; x <= p.window.xmax; ++x)
                    v[static_cast<std::size_t>(y - p.window.ymin) * w + static_cast<std::size_t>(x - p.window.xmin)] =
                        c.value(x, y);
            if (c.type == Imf::HALF) {
                halves.emplace_back(v.begin(), v.end());
                frame.insert(c.name, Imf::Slice::Make(Imf::HALF, halves.back().data(),
                                                      Imath::Box2i({p.window.xmin, p.window.ymin}, {p.window.xmax, p.window.ymax})));
            } else {
                floats.push_back(std::move(v));
                frame.insert(c.name, Imf::Slice::Make(Imf::FLOAT, floats.back().data(),
                                                      Imath::Box2i({p.window.xmin, p.window.ymin}, {p.window.xmax, p.window.ymax})));
            }
        }
        Imf::OutputPart part(out, static_cast<int>(i));
        part.setFrameBuffer(frame);
        part.writePixels(p.window.height());
    }
}

}  // namespace

TEST(Repack, PartsOfOtherWindowsLongNamesAndALayerThatKeepsItsPartsName) {
    TempDir dir;
    const std::string type = "a_very_long_cryptomatte_type_name_for_tests";  // channels over 31 bytes
    const std::string key = "abc1234";
    const std::vector<std::pair<std::string, std::string>> metadata{
        {"cryptomatte/" + key + "/name", type},
        {"cryptomatte/" + key + "/hash", "MurmurHash3_32"},
        {"cryptomatte/" + key + "/conversion", "uint32_to_float32"},
        {"cryptomatte/" + key + "/manifest", manifest_of({"a", "b"})}};
    Part beauty{"rgba", {0, 0, 7, 5}, {}, metadata};
    for (const char* c : {"R", "G", "B"})
        beauty.channels.push_back({c, Imf::HALF, [](int x, int y) { return 0.25f * x + 0.5f * y; }});
    beauty.attributes.push_back({"owner", "me"});
    Part diffuse{"diffuse", {2, 1, 9, 7}, {}, metadata};  // past the beauty's window
    for (const char* c : {"R", "G", "B", "A"})
        diffuse.channels.push_back({c, Imf::FLOAT, [](int x, int y) { return 1.0f + x + 10.0f * y; }});
    diffuse.attributes.push_back({"owner", "someone else"});
    Part crypto{"crypto", {1, 1, 6, 4}, {}, metadata};
    const auto rank = [](int r, bool coverage) {
        return [r, coverage](int x, int) {
            // Unsorted: b 0.25 before a 0.75 on the left half.
            const bool left = x < 4;
            if (r == 0) return coverage ? (left ? 0.25f : 1.0f) : id_to_float(kB);
            if (r == 1) return coverage ? (left ? 0.75f : 0.0f) : (left ? id_to_float(kA) : 0.0f);
            return 0.0f;
        };
    };
    for (int layer = 0; layer < 2; ++layer)
        for (int c = 0; c < 4; ++c)
            crypto.channels.push_back({fmt::format("{}{:02d}.{}", type, layer, "RGBA"[c]), Imf::FLOAT,
                                       rank(2 * layer + c / 2, c % 2 == 1)});
    write_parts(dir / "in.exr", {beauty, diffuse, crypto}, {0, 0, 7, 5});

    const CommandResult r = cli({"repack", (dir / "in.exr").string(), "-o", (dir / "out.exr").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, (dir / "out.exr").string() + ": " + type + ": 4 ranks, 12 pixels reordered, manifest embedded (2 names)\n");
    EXPECT_EQ(r.err, "cryptomatte: warning: " + (dir / "in.exr").string() +
                         ": part 1 holds another value of the attribute owner; the output keeps part 0's\n");
    const Imf::MultiPartInputFile out((dir / "out.exr").c_str());
    ASSERT_EQ(out.parts(), 1);
    const Imf::Header& h = out.header(0);
    EXPECT_EQ(to_box_of(h.dataWindow()), (Box{0, 0, 9, 7}));  // the union of the parts' windows
    std::map<std::string, Imf::PixelType> expected{{"R", Imf::HALF},         {"G", Imf::HALF},
                                                   {"B", Imf::HALF},         {"diffuse.R", Imf::FLOAT},
                                                   {"diffuse.G", Imf::FLOAT}, {"diffuse.B", Imf::FLOAT},
                                                   {"diffuse.A", Imf::FLOAT}};
    for (int layer = 0; layer < 2; ++layer)
        for (int c = 0; c < 4; ++c) expected[fmt::format("{}{:02d}.{}", type, layer, "RGBA"[c])] = Imf::FLOAT;
    EXPECT_EQ(channel_types(h), expected);  // diffuse's A is not left bare beside the beauty
    EXPECT_EQ(h.typedAttribute<Imf::StringAttribute>("owner").value(), "me");
    const FloatImage image = read_image(dir / "out.exr");
    EXPECT_EQ(at(image, "diffuse.A", 9, 7), 1.0f + 9 + 70.0f);
    EXPECT_EQ(at(image, "diffuse.A", 1, 1), 0.0f);  // outside the part's window
    EXPECT_EQ(at(image, "R", 7, 5), static_cast<float>(half(0.25f * 7 + 0.5f * 5)));
    EXPECT_EQ(rank_at(image, type, 0, 2, 2), (std::pair<Id, float>{kA, 0.75f}));
    EXPECT_EQ(rank_at(image, type, 1, 2, 2), (std::pair<Id, float>{kB, 0.25f}));
    const CommandResult d = cli({"diff", (dir / "in.exr").string(), (dir / "out.exr").string()});
    EXPECT_EQ(d.exit_code, 0) << d.out << d.err;
    EXPECT_NE(d.out.find(type + ": pass, 0 of 2 names differ"), std::string::npos) << d.out;
}

TEST(Repack, CuttingRanksDropsTheBackgroundFirstAndReportsTheRest) {
    TempDir dir;
    SyntheticExr spec;
    spec.with_metadata(manifest_of({"a", "b", "c"}));
    spec.pixel = [](int x, int) -> RankList {
        if (x == 7) return {{kB, 0.5f}, {kC, 0.2f}, {kA, std::numeric_limits<float>::quiet_NaN()}};
        return {{kB, 0.5f}, {kBackgroundId, 0.25f}, {kA, 0.15f}, {kC, 0.1f}};
    };
    write_exr(dir / "in.exr", spec);
    const CommandResult r =
        cli({"repack", (dir / "in.exr").string(), "-o", (dir / "out.exr").string(), "--ranks", "2", "--preview", "drop"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // 42 pixels (x < 7) keep b and a, the background cut first, and lose c's 0.1; column 7 drops
    // a NaN, which no sum takes.
    EXPECT_EQ(r.out, (dir / "out.exr").string() +
                         ": CryptoObject: 2 ranks of 6, 0 pixels reordered, manifest embedded (3 names); dropped "
                         "coverage 4.2 over 42 pixels, at most 0.1 in one pixel and 0.1 of one name (at 0,0); 6 "
                         "dropped ranks of NaN or infinite coverage left out\n");
    const FloatImage image = read_image(dir / "out.exr");
    EXPECT_EQ(rank_at(image, "CryptoObject", 0, 3, 3), (std::pair<Id, float>{kB, 0.5f}));
    EXPECT_EQ(rank_at(image, "CryptoObject", 1, 3, 3), (std::pair<Id, float>{kA, 0.15f}));  // not the background
    EXPECT_EQ(rank_at(image, "CryptoObject", 1, 7, 3), (std::pair<Id, float>{kC, 0.2f}));
}

TEST(Repack, ASidecarThatCannotBeWrittenStopsASequenceBeforeAnyFrame) {
    TempDir dir;
    write_exr(dir / "shot.1001.exr", unsorted_parts());
    write_exr(dir / "shot.1002.exr", unsorted_parts());
    fs::create_directory(dir / "out.1002.CryptoObject.json");  // in the way of frame 1002's sidecar
    const CommandResult r = cli({"repack", (dir / "shot.####.exr").string(), "-o", (dir / "out.####.exr").string(),
                                 "--sidecar"});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("out.1002.CryptoObject.json"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.1001.exr"));
    EXPECT_FALSE(fs::exists(dir / "out.1001.CryptoObject.json"));
}

namespace {

std::vector<std::string> lint_codes(const std::vector<std::string>& args) {
    std::vector<std::string> full{"lint"};
    full.insert(full.end(), args.begin(), args.end());
    full.push_back("--json");
    const CommandResult r = cli(full);
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;  // infos: the file is right, a host is not
    std::vector<std::string> codes;
    for (std::size_t at = r.out.find("\"code\":"); at != std::string::npos; at = r.out.find("\"code\":", at + 1)) {
        const std::size_t open = r.out.find('"', at + 7) + 1;
        codes.push_back(r.out.substr(open, r.out.find('"', open) - open));
    }
    return codes;
}

bool has(const std::vector<std::string>& codes, const std::string& code) {
    return std::find(codes.begin(), codes.end(), code) != codes.end();
}

}  // namespace

TEST(Repack, LintSaysWhatRepackFixesAndRepackFixesIt) {
    TempDir dir;
    write_exr(dir / "parts.exr", unsorted_parts());
    const CommandResult text = cli({"lint", (dir / "parts.exr").string()});
    EXPECT_EQ(text.exit_code, 0) << text.out;
    EXPECT_NE(text.out.find("CryptoObject: info: the ranks are in parts 0 (CryptoObject00), 1 (CryptoObject01), 2 "
                            "(CryptoObject02), and the Psyop Nuke gizmo and the Fusion fuse read only part 0; fix: "
                            "cryptomatte repack (one part) [type-outside-part-0]"),
              std::string::npos)
        << text.out;
    EXPECT_NE(text.out.find("CryptoObject: info: 16 pixels hold their ranks out of coverage order (33% of the data "
                            "window), where the spec sorts them: tools that take rank 0 as the pixel's object read "
                            "another ID there; fix: cryptomatte repack (sorts them) [unsorted-ranks]"),
              std::string::npos)
        << text.out;
    ASSERT_EQ(cli({"repack", (dir / "parts.exr").string(), "-o", (dir / "fixed.exr").string()}).exit_code, 0);
    const std::vector<std::string> fixed = lint_codes({(dir / "fixed.exr").string()});
    EXPECT_FALSE(has(fixed, "type-outside-part-0"));
    EXPECT_FALSE(has(fixed, "unsorted-ranks"));
    EXPECT_TRUE(has(fixed, "preview-layer"));
    EXPECT_FALSE(has(lint_codes({(dir / "parts.exr").string(), "--ignore", "unsorted-ranks"}), "unsorted-ranks"));

    // A sidecar-only manifest, embedded by repack.
    EXPECT_TRUE(has(lint_codes({kSidecar}), "sidecar-manifest"));
    ASSERT_EQ(cli({"repack", kSidecar, "-o", (dir / "embedded.exr").string()}).exit_code, 0);
    EXPECT_FALSE(has(lint_codes({(dir / "embedded.exr").string()}), "sidecar-manifest"));

    // A dotted layer name, which Nuke renames.
    SyntheticExr dotted = unsorted_parts();
    dotted.part_per_layer = dotted.prefix_with_part_name = false;
    dotted.type_name = "ViewLayer.CryptoObject";
    dotted.with_metadata(manifest_of({"a", "b", "c"}));
    write_exr(dir / "dotted.exr", dotted);
    const CommandResult renamed = cli({"lint", (dir / "dotted.exr").string()});
    EXPECT_NE(renamed.out.find("ViewLayer.CryptoObject: info: Nuke renames the layer ViewLayer.CryptoObject to "
                               "ViewLayer_CryptoObject, so its layers and the metadata disagree; fix: cryptomatte "
                               "repack --nuke-names [nuke-renamed-layer]"),
              std::string::npos)
        << renamed.out;
    ASSERT_EQ(cli({"repack", (dir / "dotted.exr").string(), "-o", (dir / "nuke.exr").string(), "--nuke-names"}).exit_code, 0);
    EXPECT_FALSE(has(lint_codes({(dir / "nuke.exr").string()}), "nuke-renamed-layer"));

    // A manifest of 1,002 names, of which the pixels hold 2: prune's work.
    std::string manifest = "{\"a\":\"" + id_to_hex(kA) + "\",\"b\":\"" + id_to_hex(kB) + "\"";
    for (int i = 0; i < 1000; ++i) {
        const std::string n = fmt::format("/obj/instance{}:instances:{}", i / 10, i % 10);
        manifest += fmt::format(",\"{}\":\"{}\"", n, id_to_hex(id_from_name(n)));
    }
    SyntheticExr big;
    big.with_metadata(manifest + "}");
    big.pixel = [](int x, int) { return x < 4 ? RankList{{kA, 1.0f}} : RankList{{kB, 1.0f}}; };
    write_exr(dir / "big.exr", big);
    const CommandResult oversized = cli({"lint", (dir / "big.exr").string()});
    EXPECT_NE(oversized.out.find("CryptoObject: info: the manifest names 1002, and the pixels hold 2 of them (501 "
                                 "times fewer): every host parses every name when it opens the file; fix: cryptomatte "
                                 "prune (keeps the names the pixels hold) [oversized-manifest]"),
              std::string::npos)
        << oversized.out;
    ASSERT_EQ(cli({"prune", (dir / "big.exr").string(), "-o", (dir / "pruned.exr").string()}).exit_code, 0);
    EXPECT_FALSE(has(lint_codes({(dir / "pruned.exr").string()}), "oversized-manifest"));
}

TEST(Repack, VerboseSaysWhichDecoderReadTheRanks) {
    TempDir dir;
    const CommandResult used = cli({"repack", kCornell, "-o", (dir / "a.exr").string(), "-v"});
    ASSERT_EQ(used.exit_code, 0) << used.err;
    EXPECT_NE(used.err.find(kCornell + ": chunk-decoder: used"), std::string::npos) << used.err;
    const CommandResult declined = cli({"repack", kMulti, "-o", (dir / "b.exr").string(), "-v"});
    ASSERT_EQ(declined.exit_code, 0) << declined.err;
    EXPECT_NE(declined.err.find(kMulti + ": chunk-decoder: declined (not-scanline): part 0 is tiled; OpenEXR's reader "
                                         "reads it"),
              std::string::npos)
        << declined.err;
}
