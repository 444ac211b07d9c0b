// Extraction straight from a file (cryptomatte/extract.h): the matte of a selection and
// Decryptomatte's channels written to files, streamed or one file per name, with their
// provenance; and errors and warnings that name the file and type where they are made.
#include "nodes/decrypt_channels.h"
#include "output/exr_layouts.h"
#include "support/fixtures.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/extract.h>
#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/nodes/decryptomatte.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputPart.h>
#include <ImfMultiPartInputFile.h>
#include <ImfStringAttribute.h>
#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

// 8x6: left half a 0.75 / b 0.25, right half b 1.0.
fs::path write_sample(const TempDir& dir) {
    SyntheticExr spec;
    spec.pixel = [](int x, int) -> RankList {
        if (x < 4) return {{kA, 0.75f}, {kB, 0.25f}};
        return {{kB, 1.0f}};
    };
    spec.with_metadata(manifest_of({"a", "b"}));
    write_exr(dir / "s.exr", spec);
    return dir / "s.exr";
}

Box exr_box(const Imath::Box2i& b) { return Box{b.min.x, b.min.y, b.max.x, b.max.y}; }

std::vector<DecryptChannel> plan_all(const Manifest& manifest) {
    Decryptomatte node;
    node.parameters().set("all", true);
    return node.plan(manifest);
}

}  // namespace

TEST(Extract, MatteOfASelectionWithItsProvenance) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(write_sample(dir));
    const CryptomatteType& type = file.type("");
    const MatteList selection = MatteList::parse("a");
    extract_matte(file, type, selection.resolve(type.manifest.get()), selection.format(), dir / "a.exr");
    const FloatImage matte = read_image(dir / "a.exr");
    ASSERT_EQ(matte.channels, std::vector<std::string>{"A"});
    EXPECT_DOUBLE_EQ(matte.sum(0), 24 * 0.75);  // 4x6 pixels at 0.75
    EXPECT_EQ(matte.metadata.at("cryptomatteMatte/source"), file.path().string());
    EXPECT_EQ(matte.metadata.at("cryptomatteMatte/layer"), "CryptoObject");
    EXPECT_EQ(matte.metadata.at("cryptomatteMatte/selection"), "a");
}

TEST(Extract, DecryptStreamsEveryChannelIntoOneExr) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(write_sample(dir));
    const CryptomatteType& type = file.type("");
    const auto channels = plan_all(*type.manifest);
    write_decrypt(file, type, {.channels = channels, .output = dir / "all.exr"});
    const FloatImage all = read_image(dir / "all.exr");
    ASSERT_EQ(all.channels, (std::vector<std::string>{"a", "b"}));
    EXPECT_DOUBLE_EQ(all.sum(0), 24 * 0.75);
    EXPECT_DOUBLE_EQ(all.sum(1), 24 * 0.25 + 24 * 1.0);
    EXPECT_EQ(all.metadata.at("decryptomatte/layer"), "CryptoObject");
    EXPECT_EQ(all.metadata.at("decryptomatte/channel/b"), "b");
    EXPECT_EQ(all.metadata.at("cryptomatteMatte/source"), file.path().string());

    // The sink gets the same pixels, band by band, top to bottom.
    double b_sum = 0;
    int rows = 0;
    stream_mattes(file, type, decrypt_id_sets(channels), {}, decrypt_channel_names(channels),
                  [&](const FloatImage& band) {
                      EXPECT_EQ(band.window.ymin, rows);
                      rows += band.window.height();
                      b_sum += band.sum(1);
                  });
    EXPECT_EQ(rows, 6);
    EXPECT_DOUBLE_EQ(b_sum, all.sum(1));
}

TEST(Extract, DecryptWritesOneFilePerNameForAPattern) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(write_sample(dir));
    const CryptomatteType& type = file.type("");
    const auto channels = plan_all(*type.manifest);
    const fs::path pattern = dir / "m_{name}.png";
    EXPECT_TRUE(is_per_channel_pattern(pattern));
    const auto files = decrypt_outputs(pattern, channels);
    ASSERT_EQ(files, (std::vector<fs::path>{dir / "m_a.png", dir / "m_b.png"}));
    EXPECT_EQ(decrypt_outputs(dir / "all.exr", channels), std::vector<fs::path>{dir / "all.exr"});
    write_decrypt(file, type, {.channels = channels, .output = pattern});
    const FloatImage b = read_image(files[1]);
    ASSERT_EQ(b.channels.size(), 1u);
    EXPECT_NEAR(b.sum(0), 24 * 0.25 + 24 * 1.0, 1e-3);  // 16-bit PNG
}

TEST(Extract, RefusesWhatItCannotDoBeforeAnyOutput) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(write_sample(dir));
    const CryptomatteType& type = file.type("");
    const std::string where = file.path().string() + ": CryptoObject: ";
    EXPECT_EQ(error_text([&] { write_decrypt(file, type, {.output = dir / "none.exr"}); }), where + "nothing selected");
    // Five channels do not fit in a PNG; the EXR that is read is never overwritten.
    Manifest five;
    for (const char* name : {"a", "b", "c", "d", "e"}) five.add(name, id_from_name(name));
    EXPECT_EQ(error_text([&] {
                  write_decrypt(file, type,
                                {.channels = plan_all(five),
                                 .output = dir / "x.png",
                                 .layout = DecryptLayout::Channels,
                                 .caller = "decrypt"});
              }),
              (dir / "x.png").string() + ": decrypt writes 5 channels; only .exr and .tif hold them");
    EXPECT_NE(
        error_text([&] { write_decrypt(file, type, {.channels = plan_all(*type.manifest), .output = file.path()}); }),
        "(no error)");
    EXPECT_NE(error_text([&] { extract_matte(file, type, {kA}, "a", file.path()); }), "(no error)");
    EXPECT_FALSE(fs::exists(dir / "none.exr"));
    EXPECT_FALSE(fs::exists(dir / "x.png"));
    EXPECT_EQ(read_image(file.path()).channels.size(), 15u);  // 6 ranks in 3 layers, and the preview
}

TEST(Location, SelectionErrorsAndWarningsNameTheFileAndType) {
    const Location where{"shot.exr", "CryptoObject"};
    EXPECT_EQ(error_text([&] { MatteList::parse("a, ,b", where); }),
              "shot.exr: CryptoObject: matte list: empty entry at column 4");
    Manifest manifest;
    manifest.add("a", kA);
    Warnings warnings;
    MatteList::parse("zz*, b").resolve(&manifest, &warnings, where);
    ASSERT_EQ(warnings.size(), 2u);
    EXPECT_EQ(warnings[0].text(), "shot.exr: CryptoObject: zz* matches no name in the manifest");
    EXPECT_EQ(warnings[0].code, kMatchesNothing);
    EXPECT_EQ(warnings[1].file, "shot.exr");
    EXPECT_EQ(warnings[1].code, kNotInManifest);

    Decryptomatte node;
    node.parameters().set("matte_list", std::string("\"open"));
    EXPECT_EQ(error_text([&] { node.plan(manifest, nullptr, where); }),
              "shot.exr: CryptoObject: matte list: unterminated quote at column 1");
    node.parameters().set("matte_list", std::string());
    EXPECT_EQ(error_text([&] { node.plan(manifest, nullptr, where); }),
              "shot.exr: CryptoObject: Decryptomatte: nothing selected; give a matte list or all");
}

namespace {

// The smallest box holding every non-zero pixel of channel c, or an empty box.
Box nonzero_box(const FloatImage& image, std::size_t c) {
    Box box;
    for (int y = image.window.ymin; y <= image.window.ymax; ++y)
        for (int x = image.window.xmin; x <= image.window.xmax; ++x)
            if (image.at(x, y, c) != 0.0f) box = box.united(Box{x, y, x, y});
    return box;
}

// Every pixel of `dense`'s channel c equals `cropped` (bits), 0 outside its window.
void expect_same_matte(const FloatImage& dense, std::size_t c, const FloatImage& cropped, std::size_t cc = 0) {
    for (int y = dense.window.ymin; y <= dense.window.ymax; ++y)
        for (int x = dense.window.xmin; x <= dense.window.xmax; ++x) {
            const float want = dense.at(x, y, c);
            const float got = cropped.window.contains(x, y) ? cropped.at(x, y, cc) : 0.0f;
            ASSERT_EQ(std::memcmp(&want, &got, sizeof got), 0) << dense.channels[c] << " at " << x << "," << y;
        }
}

const fs::path kMultichannel = fs::path(CRYPTOMATTE_SOURCE_DIR) / "samples/psyop/multichannel.exr";

}  // namespace

TEST(CroppedMattes, TheDenseMattesBitForBitInTheirTrueBoxes) {
    // crypto_object of the Psyop sample: 407 names, soft edges, overlaps in every rank.
    const CryptomatteFile file = CryptomatteFile::open(kMultichannel);
    const CryptomatteType& type = file.type("crypto_object");
    const auto channels = plan_all(*type.manifest);
    const auto sets = decrypt_id_sets(channels);
    const auto names = decrypt_channel_names(channels);
    const FloatImage dense = compute_mattes(file, type, sets, {}, names);
    for (int threads : {1, 2}) {
        const std::vector<FloatImage> cropped =
            compute_cropped_mattes(file, type, sets, {}, names, std::nullopt, threads);
        ASSERT_EQ(cropped.size(), channels.size());
        int empty = 0;
        for (std::size_t c = 0; c < channels.size(); ++c) {
            SCOPED_TRACE(names[c]);
            EXPECT_EQ(cropped[c].window, nonzero_box(dense, c));
            EXPECT_EQ(cropped[c].display_window, type.display_window);
            EXPECT_EQ(cropped[c].channels, std::vector<std::string>{names[c]});
            expect_same_matte(dense, c, cropped[c]);
            empty += cropped[c].window.empty();
        }
        EXPECT_EQ(empty, 107);  // names of the manifest that no pixel holds: empty, as their dense mattes
    }
    // The boxes are far smaller than the frame: what the outputs cost.
    std::size_t pixels = 0;
    for (const FloatImage& m : compute_cropped_mattes(file, type, sets, {}, names)) pixels += m.plane_size();
    EXPECT_LT(pixels, dense.plane_size() * channels.size() / 20);
}

TEST(CroppedMattes, PartsReadBackBitExactThroughEveryReader) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(kMultichannel);
    const CryptomatteType& type = file.type("crypto_material");
    auto channels = plan_all(*type.manifest);
    // One name the picture does not hold: written as a one-pixel part, and reported.
    channels.push_back({"not_there", "not_there", {id_from_name("not_there")}, "not_there"});
    const FloatImage dense =
        compute_mattes(file, type, decrypt_id_sets(channels), {}, decrypt_channel_names(channels));
    const fs::path out = dir / "parts.exr";
    EXPECT_EQ(write_decrypt(file, type, {.channels = channels, .output = out, .layout = DecryptLayout::Parts}),
              std::vector<std::string>{"not_there"});

    // OpenEXR: one part per name, named as its channel, the true box as its data window.
    Imf::MultiPartInputFile exr(out.c_str());
    ASSERT_EQ(exr.parts(), static_cast<int>(channels.size()));
    for (std::size_t p = 0; p < channels.size(); ++p) {
        SCOPED_TRACE(channels[p].channel);
        const Imf::Header& header = exr.header(static_cast<int>(p));
        EXPECT_EQ(header.name(), channels[p].channel);
        EXPECT_EQ(header.channels().findChannel(channels[p].channel)->type, Imf::FLOAT);
        const Box box = exr_box(header.dataWindow());
        const Box expected = nonzero_box(dense, p);
        EXPECT_EQ(box, (expected.empty() ? Box{0, 0, 0, 0} : expected));
        EXPECT_EQ(exr_box(header.displayWindow()), type.display_window);
        EXPECT_EQ(header.typedAttribute<Imf::StringAttribute>("cryptomatteMatte/name").value(), channels[p].name);
        FloatImage part(box, type.display_window, {channels[p].channel});
        Imf::InputPart in(exr, static_cast<int>(p));
        Imf::FrameBuffer fb;
        fb.insert(channels[p].channel, Imf::Slice::Make(Imf::FLOAT, part.plane(0), Imath::V2i(box.xmin, box.ymin),
                                                        box.width(), box.height(), sizeof(float),
                                                        sizeof(float) * static_cast<std::size_t>(box.width())));
        in.setFrameBuffer(fb);
        in.readPixels(box.ymin, box.ymax);
        expect_same_matte(dense, p, part);
    }

    // OpenImageIO: one subimage per part, with the same windows and pixels.
    auto input = OIIO::ImageInput::open(out.string());
    ASSERT_TRUE(input);
    int subimages = 0;
    for (; input->seek_subimage(subimages, 0); ++subimages) {
        const OIIO::ImageSpec& spec = input->spec();
        const std::size_t p = static_cast<std::size_t>(subimages);
        ASSERT_LT(p, channels.size());
        FloatImage part(Box{spec.x, spec.y, spec.x + spec.width - 1, spec.y + spec.height - 1}, type.display_window,
                        {spec.channelnames.at(0)});
        ASSERT_TRUE(input->read_image(subimages, 0, 0, 1, OIIO::TypeDesc::FLOAT, part.plane(0)));
        EXPECT_EQ(part.channels[0], channels[p].channel);
        expect_same_matte(dense, p, part);
    }
    EXPECT_EQ(subimages, static_cast<int>(channels.size()));

    // Ours: every part's channel, over the union of the windows.
    const FloatImage back = read_image(out);
    ASSERT_EQ(back.channels, decrypt_channel_names(channels));
    for (std::size_t p = 0; p < channels.size(); ++p) expect_same_matte(dense, p, back, p);
    EXPECT_EQ(back.metadata.at("decryptomatte/layer"), "crypto_material");
}

TEST(CroppedMattes, OneFilePerNameCroppedOrWholeByFormat) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(write_sample(dir));
    const CryptomatteType& type = file.type("");
    auto channels = plan_all(*type.manifest);
    channels.push_back({"c", "c", {id_from_name("c")}, "c"});
    EXPECT_EQ(write_decrypt(file, type, {.channels = channels, .output = dir / "m_{name}.exr"}),
              std::vector<std::string>{"c"});
    // a covers the left half only: its file's data window is that half, its display the frame.
    Imf::MultiPartInputFile a((dir / "m_a.exr").c_str());
    EXPECT_EQ(exr_box(a.header(0).dataWindow()), (Box{0, 0, 3, 5}));
    EXPECT_EQ(exr_box(a.header(0).displayWindow()), (Box{0, 0, 7, 5}));
    const FloatImage am = read_image(dir / "m_a.exr");
    EXPECT_DOUBLE_EQ(am.sum(0), 24 * 0.75);
    EXPECT_EQ(am.metadata.at("cryptomatteMatte/name"), "a");
    EXPECT_EQ(read_image(dir / "m_b.exr").window, (Box{0, 0, 7, 5}));
    const FloatImage c = read_image(dir / "m_c.exr");
    EXPECT_EQ(c.window, (Box{0, 0, 0, 0}));  // nothing: one pixel of 0
    EXPECT_EQ(c.at(0, 0), 0.0f);
    // PNG has no data window: the whole frame.
    write_decrypt(file, type, {.channels = channels, .output = dir / "p_{name}.png"});
    EXPECT_EQ(read_image(dir / "p_a.png").window, (Box{0, 0, 7, 5}));
    EXPECT_NEAR(read_image(dir / "p_a.png").sum(0), 24 * 0.75, 1e-3);
    // The parts layout is one EXR.
    EXPECT_EQ(error_text([&] {
                  write_decrypt(file, type,
                                {.channels = channels, .output = dir / "x_{name}.exr", .layout = DecryptLayout::Parts});
              }),
              (dir / "x_{name}.exr").string() +
                  ": the parts layout writes one file; a {name} pattern writes one file per name");
    EXPECT_EQ(error_text([&] {
                  write_decrypt(file, type,
                                {.channels = channels, .output = dir / "x.tif", .layout = DecryptLayout::Parts});
              }),
              (dir / "x.tif").string() + ": the parts layout is EXR only; use .exr");
}

TEST(CroppedMattes, HalfOutputsRoundEveryValueAndFloatStaysExact) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(kMultichannel);
    const CryptomatteType& type = file.type("crypto_material");
    const auto channels = plan_all(*type.manifest);
    const FloatImage dense =
        compute_mattes(file, type, decrypt_id_sets(channels), {}, decrypt_channel_names(channels));
    WriteOptions half_write;
    half_write.half = true;
    for (const DecryptLayout layout : {DecryptLayout::Channels, DecryptLayout::Parts}) {
        const fs::path out = dir / (layout == DecryptLayout::Parts ? "parts.exr" : "channels.exr");
        write_decrypt(file, type, {.channels = channels, .output = out, .layout = layout, .write = half_write});
        Imf::MultiPartInputFile exr(out.c_str());
        EXPECT_EQ(exr.header(0).channels().begin().channel().type, Imf::HALF);
        const FloatImage back = read_image(out);
        std::size_t rounded = 0;
        for (std::size_t c = 0; c < channels.size(); ++c)
            for (int y = dense.window.ymin; y <= dense.window.ymax; ++y)
                for (int x = dense.window.xmin; x <= dense.window.xmax; ++x) {
                    const float want = static_cast<float>(half(dense.at(x, y, c)));
                    const float got = back.window.contains(x, y) ? back.at(x, y, c) : 0.0f;
                    ASSERT_EQ(got, want);
                    rounded += want != dense.at(x, y, c);
                }
        EXPECT_GT(rounded, 1000u);  // soft edges do round
    }
    write_decrypt(file, type, {.channels = channels, .output = dir / "float.exr"});
    Imf::MultiPartInputFile exr((dir / "float.exr").c_str());
    EXPECT_EQ(exr.header(0).channels().begin().channel().type, Imf::FLOAT);
}

TEST(ReadImage, PartsFarApartAreRefusedNotAllocated) {
    // Two 2x2 parts, each window fine on its own, 40,000 pixels apart: together 1.6 billion
    // pixels, which reading as one image would try to allocate.
    TempDir dir;
    const Box display{0, 0, 99, 99};
    FloatImage near(Box{0, 0, 1, 1}, display, {"A"});
    FloatImage far(Box{40000, 40000, 40001, 40001}, display, {"A"});
    near.plane(0)[0] = 0.5f;
    far.plane(0)[3] = 0.25f;
    const fs::path path = dir / "apart.exr";
    write_exr_parts(path, {near, far}, {"near", "far"});
    EXPECT_EQ(error_text([&] { read_image(path); }),
              path.string() + ": the parts' data windows span 40002x40002 pixels together, over 1073741824; refused");
    // Close together, both are read, the second part's channel by its part name.
    far.window = Box{4, 4, 5, 5};
    write_exr_parts(dir / "close.exr", {near, far}, {"near", "far"});
    const FloatImage close = read_image(dir / "close.exr");
    EXPECT_EQ(close.channels, (std::vector<std::string>{"A", "far.A"}));
    EXPECT_EQ(close.window, (Box{0, 0, 5, 5}));
    EXPECT_EQ(close.at(0, 0, 0), 0.5f);
    EXPECT_EQ(close.at(5, 5, 1), 0.25f);
    EXPECT_EQ(close.at(5, 5, 0), 0.0f);
    // Names must be given for every part, and be unique (OpenEXR's rule), or nothing is written.
    EXPECT_EQ(error_text([&] { write_exr_parts(dir / "x.exr", {near, far}, {"one"}); }),
              (dir / "x.exr").string() + ": 1 part names given for 2 parts");
    EXPECT_EQ(error_text([&] { write_exr_parts(dir / "y.exr", {near, far}, {"same", "same"}); }),
              (dir / "y.exr").string() + ": two parts are named same");
    EXPECT_FALSE(fs::exists(dir / "x.exr"));
    EXPECT_FALSE(fs::exists(dir / "y.exr"));
}

TEST(CroppedMattes, ChannelsLayoutFromTheBoxesOrStreamedIsTheDenseMattes) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(kMultichannel);
    const CryptomatteType& type = file.type("crypto_object");
    const auto channels = plan_all(*type.manifest);
    const auto names = decrypt_channel_names(channels);
    const FloatImage dense = compute_mattes(file, type, decrypt_id_sets(channels), {}, names);
    // The boxes' pixels (a few MB) under the budget, then a budget of 0: rows streamed.
    for (const char* budget : {"2048", "0"}) {
        SCOPED_TRACE(budget);
        setenv("CRYPTOMATTE_BOX_BUDGET_MB", budget, 1);
        write_decrypt(file, type, {.channels = channels, .output = dir / "all.exr"});
        unsetenv("CRYPTOMATTE_BOX_BUDGET_MB");
        const FloatImage back = read_image(dir / "all.exr");
        ASSERT_EQ(back.channels.size(), names.size());
        ASSERT_EQ(back.window, dense.window);
        for (std::size_t c = 0; c < names.size(); ++c) {
            const std::size_t at = *back.find_channel(names[c]);
            ASSERT_EQ(std::memcmp(back.plane(at), dense.plane(c), dense.plane_size() * sizeof(float)), 0) << names[c];
        }
    }
    // The boxes matte_boxes finds are the true ones: the dense mattes' non-zero boxes.
    const std::vector<Box> boxes = matte_boxes(file, type, decrypt_id_sets(channels));
    for (std::size_t c = 0; c < names.size(); ++c) EXPECT_EQ(boxes[c], nonzero_box(dense, c)) << names[c];
}
