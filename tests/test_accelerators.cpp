// Which fast path ran (cryptomatte/accelerators.h), for every class of real input: path-like
// names of 10 to 200 bytes, UTF-8 names, 1000 names, 4K rows, every layout, compression and
// --half, and the bundled samples. Each case also checks what other readers get: every name's
// matte read back by OpenEXR (every pixel), OpenImageIO (every subimage) and our own reader
// equals the single-matte extract bit for bit (half: half(value)).
#include "nodes/decrypt_channels.h"
#include "support/run_command.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/accelerators.h>
#include <cryptomatte/extract.h>
#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/nodes/decryptomatte.h>
#include <cryptomatte/parallel.h>

#include "accelerator_log.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputPart.h>
#include <ImfMultiPartInputFile.h>
#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <thread>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

// Names as renderers write them: namespaced paths of 10 to 200 bytes, some UTF-8.
std::vector<std::string> real_names(int count) {
    std::vector<std::string> names;
    for (int i = 0; i < count; ++i) {
        std::string name;
        switch (i % 4) {
        case 0: name = fmt::format("/obj/instance1:instances:{}", i); break;
        case 1: name = fmt::format("asset{}:object_{:04d}", i % 7, i); break;
        case 2: name = fmt::format("/set/room/chaise_longue_{}/pied_arrière/écrou", i); break;  // UTF-8
        default: name = fmt::format("build://project/SHOT_0420/GROUP_{}/", i); break;
        }
        // Lengths spread from 10 to 200 bytes.
        const std::size_t target = 10 + static_cast<std::size_t>(i * 37) % 191;
        if (name.size() < target) name += std::string(target - name.size(), 'x');
        names.push_back(std::move(name));
    }
    return names;
}

// Every name visible, with soft edges: each pixel holds up to three IDs, coverage summing to 1.
fs::path write_render(const fs::path& path, const std::vector<std::string>& names, Box window,
                      Imf::Compression compression = Imf::ZIP_COMPRESSION) {
    std::vector<Id> ids;
    nlohmann::json manifest = nlohmann::json::object();
    for (const std::string& n : names) {
        ids.push_back(id_from_name(n));
        manifest[n] = id_to_hex(ids.back());
    }
    SyntheticExr spec;
    spec.display = spec.data = window;
    spec.compression = compression;
    const int width = window.width();
    spec.pixel = [ids, width](int x, int y) -> RankList {
        const std::size_t n = ids.size();
        const std::size_t first = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + x) / 3 % n;
        if ((x + y) % 5 == 0) return {{ids[first], 1.0f}};
        return {{ids[first], 0.5f}, {ids[(first + 1) % n], 0.3125f}, {ids[(first + 7) % n], 0.1875f}};
    };
    spec.with_metadata(manifest.dump());
    write_exr(path, spec);
    return path;
}

std::vector<DecryptChannel> plan_all(const Manifest& manifest) {
    Decryptomatte node;
    node.parameters().set("all", true);
    return node.plan(manifest);
}

// Every channel of every part, over the display window, through OpenEXR's C++ reader.
std::map<std::string, std::vector<float>> read_with_openexr(const fs::path& path, const Box& display) {
    std::map<std::string, std::vector<float>> planes;
    Imf::MultiPartInputFile in(path.c_str());
    const std::size_t width = static_cast<std::size_t>(display.width());
    for (int p = 0; p < in.parts(); ++p) {
        Imf::InputPart part(in, p);
        const Imath::Box2i dw = part.header().dataWindow();
        Imf::FrameBuffer frame_buffer;
        for (auto c = part.header().channels().begin(); c != part.header().channels().end(); ++c) {
            std::vector<float>& plane = planes[c.name()];
            plane.assign(width * static_cast<std::size_t>(display.height()), 0.0f);
            frame_buffer.insert(
                c.name(), Imf::Slice::Make(Imf::FLOAT, plane.data(), Imath::V2i(display.xmin, display.ymin),
                                           display.width(), display.height(), sizeof(float), sizeof(float) * width));
        }
        part.setFrameBuffer(frame_buffer);
        part.readPixels(dw.min.y, dw.max.y);
    }
    return planes;
}

// A render of `names` opened, with Decryptomatte's plan of every name.
struct OpenedRender {
    CryptomatteFile file;
    std::vector<DecryptChannel> channels;
    const CryptomatteType& type() const { return file.type("CryptoObject"); }
};

OpenedRender open_render(const TempDir& dir, const std::vector<std::string>& names, const Box& window) {
    OpenedRender render{CryptomatteFile::open(write_render(dir / "render.exr", names, window)), {}};
    render.channels = plan_all(*render.type().manifest);
    return render;
}

float as_written(float v, bool half_floats) { return half_floats ? static_cast<float>(half(v)) : v; }

struct Case {
    const char* layout;  // channels, parts, files
    const char* compression;
    bool half;
};

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
    return fmt::format("{}_{}{}", info.param.layout, info.param.compression, info.param.half ? "_half" : "");
}

class EveryLayout : public ::testing::TestWithParam<Case> {};

std::vector<Case> every_case() {
    std::vector<Case> cases;
    for (const char* layout : {"channels", "parts", "files"})
        for (const char* compression : {"none", "rle", "zips", "zip", "piz"})
            for (bool half : {false, true}) cases.push_back({layout, compression, half});
    return cases;
}

}  // namespace

TEST(AcceleratorLog, FollowsTheWorkIntoThePoolAndNests) {
    AcceleratorLog outer;
    {
        AcceleratorLog frame;
        parallel_for(0, 64, 4, [](int from, int to) {
            for (int i = from; i < to; ++i) detail::report_accelerator(kChunkWriter, fmt::format("f{}.exr", i % 8));
        }, 1);
        EXPECT_EQ(frame.reports().size(), 8u);  // each distinct report once
        // Another thread's work is its own.
        std::thread other([] {
            AcceleratorLog own;
            detail::report_accelerator(kChunkDecoder, "other.exr", "turned-off", "x");
            EXPECT_EQ(own.reports().size(), 1u);
        });
        other.join();
        EXPECT_EQ(frame.reports(kChunkDecoder).size(), 0u);
    }
    // The inner log passed every report on.
    ASSERT_EQ(outer.reports().size(), 8u);
    EXPECT_EQ(outer.reports().front().text(), "chunk-writer: used");
    const AcceleratorReport declined{"chunk-writer", "x.exr", "chunk-over-2gib", "one chunk"};
    EXPECT_EQ(declined.text(), "chunk-writer: declined (chunk-over-2gib): one chunk");
}

TEST_P(EveryLayout, LongAndUtf8NamesTakeTheFastPaths) {
    const Case& c = GetParam();
    TempDir dir;
    const Box window{0, 0, 47, 33};  // 34 rows: a partial last chunk in ZIP and PIZ
    const OpenedRender render = open_render(dir, real_names(48), window);
    const CryptomatteFile& file = render.file;
    const CryptomatteType& type = render.type();
    const std::vector<DecryptChannel>& channels = render.channels;
    ASSERT_EQ(channels.size(), 48u);

    const std::string layout = c.layout;
    const fs::path output = layout == "files" ? dir / "m_{name}.exr" : dir / "all.exr";
    WriteOptions write;
    write.compression = c.compression;
    write.half = c.half;
    AcceleratorLog log;
    write_decrypt(file, type,
                  {.channels = channels,
                   .output = output,
                   .layout = layout == "parts" ? DecryptLayout::Parts : DecryptLayout::Channels,
                   .write = write});

    // Which paths ran: the decoder, and the chunk writer for every output, in every layout.
    const std::vector<AcceleratorReport> decoder = log.reports(kChunkDecoder);
    ASSERT_EQ(decoder.size(), 1u);
    EXPECT_TRUE(decoder[0].used()) << decoder[0].text();
    const std::vector<fs::path> outputs = decrypt_outputs(output, channels);
    const std::vector<AcceleratorReport> writer = log.reports(kChunkWriter);
    ASSERT_EQ(writer.size(), outputs.size());
    for (const AcceleratorReport& r : writer) EXPECT_TRUE(r.used()) << r.file << ": " << r.text();

    // What every reader gets equals each name's single matte, bit for bit.
    for (std::size_t n = 0; n < channels.size(); ++n) {
        SCOPED_TRACE(channels[n].name);
        const FloatImage single = compute_matte(file, type, channels[n].ids);
        const fs::path path = layout == "files" ? outputs[n] : output;
        const std::string channel = layout == "files" ? "A" : channels[n].channel;
        const auto planes = read_with_openexr(path, window);
        ASSERT_TRUE(planes.count(channel)) << channel;
        const std::vector<float>& back = planes.at(channel);
        std::size_t differing = 0;
        for (std::size_t i = 0; i < back.size(); ++i) differing += back[i] != as_written(single.pixels[i], c.half);
        EXPECT_EQ(differing, 0u);
        if (layout == "files") {
            const FloatImage ours = read_image(path);  // our reader, over the matte's box
            for (int y = ours.window.ymin; y <= ours.window.ymax; ++y)
                for (int x = ours.window.xmin; x <= ours.window.xmax; ++x)
                    ASSERT_EQ(ours.at(x, y, 0), as_written(single.at(x, y, 0), c.half));
            EXPECT_EQ(ours.metadata.at("cryptomatteMatte/name"), channels[n].name);
        }
    }
    if (layout == "files") return;
    // Our reader: every channel, with the names in the metadata.
    const FloatImage ours = read_image(output);
    EXPECT_EQ(ours.channels.size(), channels.size());
    if (layout == "channels")
        for (const DecryptChannel& d : channels)
            EXPECT_EQ(ours.metadata.at(decrypt_channel_attribute(d.channel)), d.name);
    // OpenImageIO: every subimage opens, with its channel, the right size.
    auto in = OIIO::ImageInput::open(output.string());
    ASSERT_TRUE(in) << OIIO::geterror();
    int subimages = 0;
    std::size_t oiio_channels = 0;
    for (; in->seek_subimage(subimages, 0); ++subimages) {
        oiio_channels += static_cast<std::size_t>(in->spec().nchannels);
        std::vector<float> pixels(static_cast<std::size_t>(in->spec().image_pixels()) * in->spec().nchannels);
        EXPECT_TRUE(in->read_image(subimages, 0, 0, in->spec().nchannels, OIIO::TypeDesc::FLOAT, pixels.data()))
            << in->geterror();
    }
    EXPECT_EQ(subimages, layout == "parts" ? static_cast<int>(channels.size()) : 1);
    EXPECT_EQ(oiio_channels, channels.size());
}

INSTANTIATE_TEST_SUITE_P(Decrypt, EveryLayout, ::testing::ValuesIn(every_case()), case_name);

TEST(Accelerators, AThousandNamesIn4KRowsTakeTheChunkWriter) {
    TempDir dir;
    const Box window{0, 0, 3839, 9};
    const OpenedRender render = open_render(dir, real_names(1000), window);
    const CryptomatteFile& file = render.file;
    const CryptomatteType& type = render.type();
    const std::vector<DecryptChannel>& channels = render.channels;
    ASSERT_EQ(channels.size(), 1000u);
    AcceleratorLog log;
    write_decrypt(file, type, {.channels = channels, .output = dir / "all.exr"});
    const std::vector<AcceleratorReport> reports = log.reports();
    ASSERT_EQ(reports.size(), 2u);
    EXPECT_EQ(reports[0].text(), "chunk-decoder: used");
    EXPECT_EQ(reports[1].text(), "chunk-writer: used");
    EXPECT_EQ(reports[1].file, (dir / "all.exr").string());
    // Every name's channel is there and named; a sample of them equal their single matte.
    const auto planes = read_with_openexr(dir / "all.exr", window);
    ASSERT_EQ(planes.size(), 1000u);
    for (std::size_t n = 0; n < channels.size(); n += 97) {
        const FloatImage single = compute_matte(file, type, channels[n].ids);
        EXPECT_EQ(std::memcmp(planes.at(channels[n].channel).data(), single.pixels.data(),
                              single.pixels.size() * sizeof(float)),
                  0)
            << channels[n].name;
    }
}

TEST(Accelerators, TheBundledSamplesSayWhichPathRan) {
    TempDir dir;
    {
        // Arnold's multichannel sample is tiled (64x64): OpenEXR's reader decodes it.
        const CryptomatteFile file = CryptomatteFile::open(CRYPTOMATTE_SOURCE_DIR "/samples/psyop/multichannel.exr");
        const CryptomatteType& type = file.type("crypto_object");
        AcceleratorLog log;
        write_decrypt(file, type, {.channels = plan_all(*type.manifest), .output = dir / "multichannel.exr"});
        const std::vector<AcceleratorReport> reports = log.reports();
        ASSERT_EQ(reports.size(), 2u);
        EXPECT_EQ(reports[0].text(),
                  "chunk-decoder: declined (not-scanline): part 0 is tiled; OpenEXR's reader reads it");
        EXPECT_EQ(reports[1].text(), "chunk-writer: used");  // 407 names like /obj/instance1:instances:12
    }
    {
        const CryptomatteFile file =
            CryptomatteFile::open(CRYPTOMATTE_SOURCE_DIR "/samples/psyop/cornellBox_CryptoWildcard.0001.exr");
        const CryptomatteType& type = file.type("");
        AcceleratorLog log;
        write_decrypt(file, type, {.channels = plan_all(*type.manifest), .output = dir / "cornell.exr"});
        const std::vector<AcceleratorReport> reports = log.reports();
        ASSERT_EQ(reports.size(), 2u);
        EXPECT_EQ(reports[0].text(), "chunk-decoder: used");
        EXPECT_EQ(reports[1].text(), "chunk-writer: used");
    }
}

TEST(Accelerators, EveryDeclineSaysWhy) {
    TempDir dir;
    const OpenedRender render = open_render(dir, real_names(12), {0, 0, 31, 19});
    const CryptomatteFile& file = render.file;
    const CryptomatteType& type = render.type();
    const std::vector<DecryptChannel>& channels = render.channels;
    {
        // Boxes over the budget: the rows are streamed through OpenEXR's writer, and said so.
        ::setenv("CRYPTOMATTE_BOX_BUDGET_MB", "0", 1);
        AcceleratorLog log;
        write_decrypt(file, type, {.channels = channels, .output = dir / "streamed.exr"});
        ::unsetenv("CRYPTOMATTE_BOX_BUDGET_MB");
        const std::vector<AcceleratorReport> writer = log.reports(kChunkWriter);
        ASSERT_EQ(writer.size(), 1u);
        EXPECT_EQ(writer[0].decline, "boxes-over-budget");
        EXPECT_TRUE(writer[0].detail.starts_with("the mattes' boxes would hold 0 MiB, over the 0 MiB budget"))
            << writer[0].detail;
    }
    {
        ::setenv("CRYPTOMATTE_WRITER", "openexr", 1);
        ::setenv("CRYPTOMATTE_DECODER", "openexr", 1);
        AcceleratorLog log;
        write_decrypt(file, type, {.channels = channels, .output = dir / "off.exr"});
        ::unsetenv("CRYPTOMATTE_WRITER");
        ::unsetenv("CRYPTOMATTE_DECODER");
        const std::vector<AcceleratorReport> reports = log.reports();
        ASSERT_EQ(reports.size(), 2u);
        EXPECT_EQ(reports[0].text(), "chunk-decoder: declined (turned-off): CRYPTOMATTE_DECODER=openexr is set");
        EXPECT_EQ(reports[1].text(), "chunk-writer: declined (turned-off): CRYPTOMATTE_WRITER=openexr is set");
    }
    {
        // Tiled ranks, and a compression the decoder does not read.
        SyntheticExr spec;
        spec.tiled = true;
        spec.with_metadata("{}");
        write_exr(dir / "tiled.exr", spec);
        spec.tiled = false;
        spec.compression = Imf::B44_COMPRESSION;
        write_exr(dir / "b44.exr", spec);
        for (const auto& [name, text] :
             {std::pair{"tiled.exr",
                        "chunk-decoder: declined (not-scanline): part 0 is tiled; OpenEXR's reader reads it"},
              std::pair{"b44.exr",
                        "chunk-decoder: declined (compression): part 0 is b44-compressed; the chunk decoder "
                        "reads none, rle, zips, zip and piz"}}) {
            const CryptomatteFile f = CryptomatteFile::open(dir / name);
            AcceleratorLog log;
            compute_matte(f, f.type(""), IdSet{id_from_name("a")});
            ASSERT_EQ(log.reports().size(), 1u) << name;
            EXPECT_EQ(log.reports()[0].text(), text);
        }
    }
}

TEST(Accelerators, ANameLongerThanExrHoldsIsRefusedBeforeAnyWork) {
    TempDir dir;
    // 240 bytes: the channel fits (255), its attribute "decryptomatte/channel/<channel>" does not.
    std::vector<std::string> names = real_names(3);
    names.push_back("/very/long/" + std::string(229, 'n'));
    const CryptomatteFile file = CryptomatteFile::open(write_render(dir / "render.exr", names, {0, 0, 15, 9}));
    const CryptomatteType& type = file.type("CryptoObject");
    const std::vector<DecryptChannel> channels = plan_all(*type.manifest);
    const std::string channel = "_very_long_" + std::string(229, 'n');
    AcceleratorLog log;
    try {
        write_decrypt(file, type, {.channels = channels, .output = dir / "all.exr"});
        ADD_FAILURE() << "written";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  fmt::format("{}: the attribute name 'decryptomatte/channel/{}' is 262 bytes; EXR names hold at "
                              "most 255, and it is never cut short",
                              (dir / "all.exr").string(), channel));
    }
    EXPECT_TRUE(log.reports().empty());  // nothing was read: refused before any work
    EXPECT_FALSE(fs::exists(dir / "all.exr"));
    // The parts layout records the names in the same attributes: refused too.
    EXPECT_THROW(
        write_decrypt(file, type, {.channels = channels, .output = dir / "parts.exr", .layout = DecryptLayout::Parts}),
        Error);
    EXPECT_FALSE(fs::exists(dir / "parts.exr"));
    // One file per name needs no such attribute: the name is a value, any length.
    write_decrypt(file, type, {.channels = channels, .output = dir / "m_{name}.exr"});
    const FloatImage longest = read_image(dir / ("m_" + channel + ".exr"));
    EXPECT_EQ(longest.metadata.at("cryptomatteMatte/name"), names.back());
}

TEST(Accelerators, TheCommandSaysWhichPathRanInVerboseAndJson) {
    TempDir dir;
    const fs::path render = write_render(dir / "render.exr", real_names(20), {0, 0, 23, 15});
    const CommandResult verbose = run_command(
        CRYPTOMATTE_CLI,
        {"extract", render.string(), "--all", "-o", (dir / "parts.exr").string(), "--layout", "parts", "-v"});
    ASSERT_EQ(verbose.exit_code, 0) << verbose.err;
    EXPECT_EQ(verbose.err, fmt::format("cryptomatte: verbose: {}: chunk-decoder: used\n"
                                       "cryptomatte: verbose: {}: chunk-writer: used\n",
                                       render.string(), (dir / "parts.exr").string()));
    // A decline, said on the same line (the command inherits the environment).
    ::setenv("CRYPTOMATTE_WRITER", "openexr", 1);
    const CommandResult declined = run_command(
        CRYPTOMATTE_CLI, {"extract", render.string(), "-s", "*", "-o", (dir / "one.exr").string(), "--verbose"});
    ::unsetenv("CRYPTOMATTE_WRITER");
    ASSERT_EQ(declined.exit_code, 0) << declined.err;
    EXPECT_EQ(declined.err, fmt::format("cryptomatte: verbose: {}: chunk-decoder: used\n"
                                        "cryptomatte: verbose: {}: chunk-writer: declined (turned-off): "
                                        "CRYPTOMATTE_WRITER=openexr is set\n",
                                        render.string(), (dir / "one.exr").string()));
    const CommandResult json =
        run_command(CRYPTOMATTE_CLI, {"decrypt", render.string(), "--all", "-o", (dir / "all.exr").string(), "--json"});
    ASSERT_EQ(json.exit_code, 0) << json.err;
    const nlohmann::json out = nlohmann::json::parse(json.out);
    const nlohmann::json& frame = out.at("files").at(0);
    EXPECT_EQ(frame.at("outputs"), nlohmann::json::array({(dir / "all.exr").string()}));
    ASSERT_EQ(frame.at("accelerators").size(), 2u);
    EXPECT_EQ(frame.at("accelerators")[0].at("accelerator"), "chunk-decoder");
    EXPECT_EQ(frame.at("accelerators")[0].at("used"), true);
    EXPECT_EQ(frame.at("accelerators")[1].at("accelerator"), "chunk-writer");
    EXPECT_EQ(frame.at("accelerators")[1].at("file"), (dir / "all.exr").string());
    EXPECT_EQ(frame.at("accelerators")[1].at("used"), true);
    EXPECT_TRUE(frame.at("accelerators")[1].at("decline").is_null());
}
