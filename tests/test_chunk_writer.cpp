// Core's chunk writer (core/src/chunk_writer.h) against OpenEXR's own writer: the files it
// writes must decode, through OpenEXR's reader, to exactly the pixels and header of OpenEXR's.
#include "exr/chunk_writer.h"
#include "exr/zip_seam.h"
#include "output/exr_layouts.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/error.h>
#include <cryptomatte/image.h>
#include <cryptomatte/image_io.h>

#include <ImfChannelList.h>
#include <Imath/half.h>
#include <ImfCompressionAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfStringAttribute.h>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

class WriterChoice {
public:
    explicit WriterChoice(const char* value) {
        if (value) setenv("CRYPTOMATTE_WRITER", value, 1);
        else unsetenv("CRYPTOMATTE_WRITER");
    }
    ~WriterChoice() { unsetenv("CRYPTOMATTE_WRITER"); }
};

// Channels given out of name order, a matte-like plane (zero rows, soft edges), an
// incompressible one (random bits, so its chunks are stored as they are) and a constant one.
FloatImage sample_image(const Box& window, const Box& display) {
    FloatImage image(window, display, {"b", "A", "a.matte", "B"});
    std::mt19937 rng(11);
    for (int y = window.ymin; y <= window.ymax; ++y)
        for (int x = window.xmin; x <= window.xmax; ++x) {
            const std::size_t i = image.index(x, y);
            const float dx = static_cast<float>(x - window.xmin) / static_cast<float>(window.width());
            image.plane(0)[i] = (y % 37 < 20 && dx > 0.3f && dx < 0.6f) ? std::min(1.0f, (dx - 0.3f) * 7.0f) : 0.0f;
            const std::uint32_t bits = rng() & 0x7f7fffffu;
            std::memcpy(&image.plane(1)[i], &bits, sizeof bits);
            image.plane(2)[i] = 0.25f;
            image.plane(3)[i] = y % 3 ? 0.0f : static_cast<float>(x) * 1e-3f;
        }
    image.metadata["cryptomatteMatte/name"] = "hero";
    image.metadata["note"] = "written twice";
    return image;
}

struct Decoded {
    Imf::Header header;
    std::map<std::string, std::vector<float>> planes;
};

Decoded decode(const fs::path& path) {
    Imf::InputFile in(path.c_str());
    Decoded d{in.header(), {}};
    const Imath::Box2i dw = in.header().dataWindow();
    const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    Imf::FrameBuffer fb;
    for (auto c = in.header().channels().begin(); c != in.header().channels().end(); ++c) {
        auto& plane = d.planes[c.name()];
        plane.assign(static_cast<std::size_t>(w) * h, -1.0f);
        fb.insert(c.name(), Imf::Slice::Make(Imf::FLOAT, plane.data(), dw.min, w, h, sizeof(float), sizeof(float) * w));
    }
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    return d;
}

void expect_same_file(const fs::path& ours, const fs::path& openexr) {
    const Decoded a = decode(ours), b = decode(openexr);
    EXPECT_EQ(a.header.dataWindow(), b.header.dataWindow());
    EXPECT_EQ(a.header.displayWindow(), b.header.displayWindow());
    EXPECT_EQ(a.header.compression(), b.header.compression());
    EXPECT_EQ(a.header.lineOrder(), b.header.lineOrder());
    EXPECT_EQ(a.header.typedAttribute<Imf::StringAttribute>("note").value(), "written twice");
    EXPECT_EQ(a.header.typedAttribute<Imf::StringAttribute>("cryptomatteMatte/name").value(), "hero");
    ASSERT_EQ(a.planes.size(), b.planes.size());
    for (const auto& [name, plane] : b.planes) {
        SCOPED_TRACE(name);
        ASSERT_EQ(a.planes.count(name), 1u);
        ASSERT_EQ(a.planes.at(name).size(), plane.size());
        EXPECT_EQ(std::memcmp(a.planes.at(name).data(), plane.data(), plane.size() * sizeof(float)), 0);
    }
}

std::vector<detail::ChannelPixels> channel_pixels(const FloatImage& image) {
    std::vector<detail::ChannelPixels> channels;
    for (std::size_t c = 0; c < image.channels.size(); ++c)
        channels.push_back({image.channels[c], image.window, image.plane(c), static_cast<std::size_t>(image.window.width())});
    return channels;
}

struct Case {
    const char* name;
    const char* compression;
    Imf::Compression exr_compression;
    Box window;
};

class ChunkWriterCases : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(ChunkWriterCases, DecodesToWhatOpenExrsWriterWrote) {
    const Case& c = GetParam();
    TempDir dir;
    const FloatImage image = sample_image(c.window, Box{0, 0, 59, 99});
    WriteOptions options;
    options.compression = c.compression;
    for (int threads : {1, 2, 3}) {
        SCOPED_TRACE(threads);
        {
            WriterChoice fast(nullptr);
            write_image(dir / "ours.exr", image, options, threads);
            // The fast path took it: written again straight through it, the same bytes.
            ASSERT_TRUE(detail::write_exr_chunks(dir / "direct.exr", image, c.exr_compression, Imf::FLOAT, threads)
                            .written());
        }
        {
            WriterChoice openexr("openexr");
            EXPECT_EQ(detail::write_exr_chunks(dir / "never.exr", image, Imf::ZIP_COMPRESSION, Imf::FLOAT, threads)
                          .decline,
                      "turned-off");
            EXPECT_FALSE(fs::exists(dir / "never.exr"));
            write_image(dir / "openexr.exr", image, options, threads);
        }
        expect_same_file(dir / "ours.exr", dir / "openexr.exr");
        expect_same_file(dir / "direct.exr", dir / "openexr.exr");
        // A chunk per thread a batch, written batch by batch: the same file.
        ASSERT_TRUE(detail::write_exr_chunks(dir / "batched.exr", image.window, image.display_window,
                                             channel_pixels(image), image.metadata, c.exr_compression, Imf::FLOAT,
                                             threads, 1)
                        .written());
        expect_same_file(dir / "batched.exr", dir / "openexr.exr");
        // Known values, so both writers cannot agree on something wrong.
        const FloatImage back = read_image(dir / "ours.exr");
        const int x = c.window.xmin + c.window.width() / 2, y = c.window.ymin;
        EXPECT_EQ(back.at(x, y, *back.find_channel("b")), image.at(x, y, 0));
        EXPECT_EQ(back.at(x, y, *back.find_channel("a.matte")), 0.25f);
    }
}

INSTANTIATE_TEST_SUITE_P(
    Compressions, ChunkWriterCases,
    ::testing::Values(
        // 41 columns, 100 rows: the last ZIP chunk holds 4 lines.
        Case{"zip", "zip", Imf::ZIP_COMPRESSION, {0, 0, 40, 99}},
        Case{"zips", "zips", Imf::ZIPS_COMPRESSION, {0, 0, 40, 99}},
        // RLE and PIZ (32 lines a chunk: the last holds 4) by OpenEXRCore's compressors.
        Case{"rle", "rle", Imf::RLE_COMPRESSION, {0, 0, 40, 99}},
        Case{"piz", "piz", Imf::PIZ_COMPRESSION, {0, 0, 40, 99}},
        Case{"none", "none", Imf::NO_COMPRESSION, {0, 0, 40, 99}},
        // A window inside the display window, off the 16-line grid, one line high, one wide.
        Case{"zip_cropped", "zip", Imf::ZIP_COMPRESSION, {7, 5, 38, 90}},
        Case{"piz_cropped", "piz", Imf::PIZ_COMPRESSION, {7, 5, 38, 90}},
        Case{"zip_one_line", "zip", Imf::ZIP_COMPRESSION, {3, 42, 50, 42}},
        Case{"zips_one_column", "zips", Imf::ZIPS_COMPRESSION, {9, 0, 9, 99}},
        Case{"rle_one_column", "rle", Imf::RLE_COMPRESSION, {9, 0, 9, 99}},
        Case{"piz_one_column", "piz", Imf::PIZ_COMPRESSION, {9, 0, 9, 99}},
        Case{"piz_one_line", "piz", Imf::PIZ_COMPRESSION, {3, 42, 50, 42}}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

TEST(ChunkWriter, DenseZipThroughOpenExrCoreAsA32BuildWritesIt) {
    // CRYPTOMATTE_ZIP=openexr: past the seam (exr/zip_seam.h), OpenEXRCore deflates dense ZIP
    // chunks; the file decodes to the same pixels.
    TempDir dir;
    for (const auto& [compression, name] : {std::pair{Imf::ZIP_COMPRESSION, "zip"}, std::pair{Imf::ZIPS_COMPRESSION, "zips"}}) {
        SCOPED_TRACE(name);
        const FloatImage image = sample_image({0, 0, 40, 99}, Box{0, 0, 59, 99});
        WriteOptions options;
        options.compression = name;
        {
            WriterChoice openexr("openexr");
            write_image(dir / "openexr.exr", image, options, 2);
        }
        setenv("CRYPTOMATTE_ZIP", "openexr", 1);
        EXPECT_FALSE(detail::hand_written_zip());
        const bool written = detail::write_exr_chunks(dir / "core.exr", image, compression, Imf::FLOAT, 2).written();
        unsetenv("CRYPTOMATTE_ZIP");
        ASSERT_TRUE(written);
        expect_same_file(dir / "core.exr", dir / "openexr.exr");
    }
    EXPECT_EQ(detail::hand_written_zip(), !detail::kOpenExrDeflatesWithLibdeflate);
}

TEST(ChunkWriter, WhatItDoesNotWriteGoesThroughOpenExr) {
    TempDir dir;
    const FloatImage image = sample_image({0, 0, 40, 30}, {0, 0, 40, 30});
    // Lossy compressions and other pixel types: not the fast path's.
    EXPECT_EQ(detail::write_exr_chunks(dir / "dwaa.exr", image, Imf::DWAA_COMPRESSION, Imf::FLOAT, 2).decline,
              "compression");
    EXPECT_EQ(detail::write_exr_chunks(dir / "uint.exr", image, Imf::ZIP_COMPRESSION, Imf::UINT, 2).decline,
              "pixel-type");
    EXPECT_FALSE(fs::exists(dir / "dwaa.exr"));
    // Two channels of one name: an error, never handed on ...
    FloatImage twice = image;
    twice.channels[1] = twice.channels[0];
    EXPECT_THROW(detail::write_exr_chunks(dir / "twice.exr", twice, Imf::ZIP_COMPRESSION, Imf::FLOAT, 2), Error);
    EXPECT_FALSE(fs::exists(dir / "twice.exr"));
    // ... and OpenEXR would keep one of them: refused before anything is written.
    try {
        write_image(dir / "twice.exr", twice);
        ADD_FAILURE() << "written";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()), (dir / "twice.exr").string() + ": two channels are named b");
    }
    EXPECT_FALSE(fs::exists(dir / "twice.exr"));
    for (const char* compression : {"piz", "rle", "none"}) {
        WriteOptions options;
        options.compression = compression;
        write_image(dir / "x.exr", image, options);
        const FloatImage back = read_image(dir / "x.exr");  // channels in EXR's name order
        for (std::size_t c = 0; c < image.channels.size(); ++c)
            EXPECT_EQ(std::memcmp(back.plane(*back.find_channel(image.channels[c])), image.plane(c),
                                  image.plane_size() * sizeof(float)),
                      0)
                << compression << " " << image.channels[c];
    }
    // An unwritable path: an error naming it, never a silent hand-over to OpenEXR's writer.
    try {
        detail::write_exr_chunks(dir / "no_such_folder" / "x.exr", image, Imf::ZIP_COMPRESSION, Imf::FLOAT, 2);
        ADD_FAILURE() << "written";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), (dir / "no_such_folder" / "x.exr").string());
        EXPECT_TRUE(e.reason().starts_with("cannot write (opening): ")) << e.reason();
    }
    // Half outputs are rounded as OpenEXR rounds (checked against its writer below).
    WriteOptions half;
    half.half = true;
    write_image(dir / "half.exr", image, half);
    Imf::InputFile in((dir / "half.exr").c_str());
    EXPECT_EQ(in.header().channels().findChannel("b")->type, Imf::HALF);
}

namespace {

// Mattes as decrypt writes them: one channel each, over a box in a frame of zeros. Boxes at
// the window's edges, one pixel, one whole row, the whole window, and none at all.
std::vector<FloatImage> sparse_mattes(const Box& window, const Box& display, std::vector<std::string>& names) {
    std::mt19937 rng(5);
    std::vector<Box> boxes = {window,
                              // reaching past the window on every side: clipped to it
                              {window.xmin - 5, window.ymin - 2, window.xmin + 30, window.ymin + 20},
                              {window.xmax - 20, window.ymax - 30, window.xmax + 9, window.ymax + 1},
                              {window.xmax, window.ymax, window.xmax, window.ymax},
                              {window.xmin, window.ymin + 3, window.xmax, window.ymin + 3},
                              {window.xmin, window.ymin, window.xmin + 2, window.ymax},
                              {}};
    for (int i = 0; i < 36; ++i) {
        const int x0 = window.xmin + static_cast<int>(rng() % static_cast<unsigned>(window.width()));
        const int y0 = window.ymin + static_cast<int>(rng() % static_cast<unsigned>(window.height()));
        boxes.push_back(Box{x0, y0, std::min(window.xmax, x0 + static_cast<int>(rng() % 40)),
                            std::min(window.ymax, y0 + static_cast<int>(rng() % 25))});
    }
    std::vector<FloatImage> mattes;
    for (std::size_t m = 0; m < boxes.size(); ++m) {
        names.push_back(fmt::format("matte{:02}", (m * 7) % boxes.size()));  // not in name order
        FloatImage matte(boxes[m], display, {"A"});
        for (float& v : matte.pixels) {
            const unsigned r = rng();
            v = r % 3 == 0 ? 0.0f : r % 3 == 1 ? 1.0f : static_cast<float>(r % 100000) / 99999.0f;
        }
        mattes.push_back(std::move(matte));
    }
    return mattes;
}

}  // namespace

TEST(ChunkWriter, SparseChannelsDecodeToOpenExrsDenseFile) {
    TempDir dir;
    const Box display{0, 0, 419, 99}, window{10, 2, 409, 98};
    std::vector<std::string> names;
    const std::vector<FloatImage> mattes = sparse_mattes(window, display, names);
    // The frame of every channel, for OpenEXR's writer: each box's pixels inside the window.
    FloatImage dense(window, display, names);
    for (std::size_t c = 0; c < mattes.size(); ++c) {
        const Box inside = mattes[c].window.intersect(window);
        for (int y = inside.ymin; y <= inside.ymax; ++y)
            for (int x = inside.xmin; x <= inside.xmax; ++x) dense.plane(c)[dense.index(x, y)] = mattes[c].at(x, y);
    }
    dense.metadata = {{"note", "written twice"}, {"cryptomatteMatte/name", "hero"}};
    // Both thread counts for ZIP, the sparse path; 2 threads for the others (OpenEXRCore's).
    for (const char* compression : {"zip", "zips", "rle", "piz", "none"})
        for (bool half : {false, true})
            for (int threads : {1, 2}) {
                if (threads == 1 && std::string_view(compression) != "zip") continue;
                SCOPED_TRACE(fmt::format("{} half={} threads={}", compression, half, threads));
                WriteOptions options;
                options.compression = compression;
                options.half = half;
                {
                    WriterChoice fast(nullptr);
                    write_exr_channels(dir / "ours.exr", window, display, mattes, names, dense.metadata, options,
                                       threads);
                }
                {
                    WriterChoice openexr("openexr");
                    write_image(dir / "openexr.exr", dense, options, threads);
                    // Without the chunk writer, band by band through OpenEXR: the same.
                    write_exr_channels(dir / "banded.exr", window, display, mattes, names, dense.metadata, options,
                                       threads);
                }
                expect_same_file(dir / "ours.exr", dir / "openexr.exr");
                expect_same_file(dir / "banded.exr", dir / "openexr.exr");
                const Decoded ours = decode(dir / "ours.exr");
                EXPECT_EQ(ours.header.channels().findChannel("matte00")->type, half ? Imf::HALF : Imf::FLOAT);
                // Known values: inside a box its pixel, outside 0.
                const std::vector<float>& corner = ours.planes.at(names[3]);
                const float value = mattes[3].pixels[0];
                EXPECT_EQ(corner.back(), half ? static_cast<float>(::half(value)) : value);
                EXPECT_EQ(std::count(corner.begin(), corner.end(), 0.0f),
                          static_cast<std::ptrdiff_t>(corner.size()) - (mattes[3].pixels[0] != 0.0f));
                EXPECT_EQ(std::count(ours.planes.at(names[6]).begin(), ours.planes.at(names[6]).end(), 0.0f),
                          static_cast<std::ptrdiff_t>(window.width()) * window.height());
                if (!half && std::string_view(compression).starts_with("zip")) {
                    // Random pixels (a third of them noise) coded box row by box row, fixed-Huffman
                    // or stored: at most 1.6 times OpenEXR's size (1.51 when measured). On renders'
                    // mattes the file is as small as zlib's (docs/performance.md).
                    EXPECT_LT(fs::file_size(dir / "ours.exr"), fs::file_size(dir / "openexr.exr") * 8 / 5);
                }
            }
}

TEST(ChunkWriter, SparseChunksOfZerosAndOfDataToTheLastByte) {
    TempDir dir;
    // 2,000 columns of four channels, so a ZIP chunk is 512 KB: rows of zeros only, a box that
    // ends on a chunk's last byte (the last channel in name order, the last column, a chunk's
    // last line), and one that starts on its first.
    const Box window{0, 0, 1999, 47};
    std::vector<std::string> names = {"d", "c", "b", "a"};
    std::vector<FloatImage> mattes;
    mattes.emplace_back(Box{1990, 20, 1999, 31}, window, std::vector<std::string>{"A"});
    mattes.emplace_back(Box{}, window, std::vector<std::string>{"A"});
    mattes.emplace_back(Box{700, 40, 1300, 40}, window, std::vector<std::string>{"A"});
    mattes.emplace_back(Box{0, 16, 3, 16}, window, std::vector<std::string>{"A"});
    for (FloatImage& m : mattes)
        for (std::size_t i = 0; i < m.pixels.size(); ++i) m.pixels[i] = 0.5f + static_cast<float>(i % 7);
    FloatImage dense(window, window, names);
    for (std::size_t c = 0; c < mattes.size(); ++c)
        for (int y = mattes[c].window.ymin; y <= mattes[c].window.ymax; ++y)
            for (int x = mattes[c].window.xmin; x <= mattes[c].window.xmax; ++x)
                dense.plane(c)[dense.index(x, y)] = mattes[c].at(x, y);
    dense.metadata = {{"note", "written twice"}, {"cryptomatteMatte/name", "hero"}};
    {
        WriterChoice fast(nullptr);
        write_exr_channels(dir / "ours.exr", window, window, mattes, names, dense.metadata);
    }
    {
        WriterChoice openexr("openexr");
        write_image(dir / "openexr.exr", dense);
    }
    expect_same_file(dir / "ours.exr", dir / "openexr.exr");
    EXPECT_EQ(read_image(dir / "ours.exr").at(1999, 31, 3), mattes[0].pixels.back());
    // A 3 MB frame of zeros but 37 data pixels and a row: a few KB.
    EXPECT_LT(fs::file_size(dir / "ours.exr"), 16000u);
}

// Random layouts of boxes, sizes and pixel types, decoded by OpenEXR's reader: every pixel is
// the box's inside and 0 outside. The sparse path's edges (a box on a chunk's first or last
// byte, data only in one half of the split, runs of every length) come up many times.
TEST(ChunkWriter, RandomSparseLayoutsDecodeExactly) {
    TempDir dir;
    std::mt19937 rng(2026);
    const auto below = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
    for (int round = 0; round < 300; ++round) {
        SCOPED_TRACE(round);
        const Box window{below(5), below(5), 0, 0};
        const Box w{window.xmin, window.ymin, window.xmin + 40 + below(400), window.ymin + below(70)};
        const int count = 1 + below(12);
        std::vector<std::string> names;
        std::vector<FloatImage> mattes;
        for (int c = 0; c < count; ++c) {
            names.push_back(fmt::format("c{}", (c * 5) % count == c ? c : c + 100));
            Box box;
            if (below(6) != 0) {
                const int x0 = w.xmin - 3 + below(w.width() + 3), y0 = w.ymin - 2 + below(w.height() + 2);
                box = Box{x0, y0, x0 + below(below(3) == 0 ? w.width() + 5 : 12), y0 + below(w.height() + 3)};
            }
            FloatImage m(box, w, {"A"});
            for (float& v : m.pixels) v = below(4) == 0 ? 0.0f : static_cast<float>(below(1000)) / 999.0f;
            mattes.push_back(std::move(m));
        }
        const bool half = below(2) == 0;
        const char* compression = below(3) == 0 ? "zips" : "zip";
        WriteOptions options;
        options.compression = compression;
        options.half = half;
        write_exr_channels(dir / "r.exr", w, w, mattes, names, {}, options, 1 + below(3));
        const Decoded back = decode(dir / "r.exr");
        ASSERT_EQ(back.planes.size(), names.size());
        for (int c = 0; c < count; ++c) {
            const std::vector<float>& plane = back.planes.at(names[static_cast<std::size_t>(c)]);
            const FloatImage& m = mattes[static_cast<std::size_t>(c)];
            for (int y = w.ymin; y <= w.ymax; ++y)
                for (int x = w.xmin; x <= w.xmax; ++x) {
                    const float v = m.window.contains(x, y) ? m.at(x, y) : 0.0f;
                    const float expected = half ? static_cast<float>(::half(v)) : v;
                    const float got = plane[static_cast<std::size_t>(y - w.ymin) * static_cast<std::size_t>(w.width()) +
                                            static_cast<std::size_t>(x - w.xmin)];
                    ASSERT_EQ(got, expected) << names[static_cast<std::size_t>(c)] << " at " << x << "," << y;
                }
        }
    }
}
