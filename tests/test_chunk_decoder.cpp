// The fast chunk decoder (core/src/chunk_decoder.h) against OpenEXR's reader: every layout it
// takes must decode bit-identically, every layout it does not take must fall back, and a
// damaged chunk must give OpenEXR's own error.
#include "support/fixtures.h"

#include <cryptomatte/accelerators.h>
#include <cryptomatte/file.h>
#include <cryptomatte/frame.h>
#include <cryptomatte/id.h>
#include <cryptomatte/rank_image.h>
#include "zeroed_floats.h"

#include "exr/chunk_decoder.h"
#include "exr/core_context.h"
#include "support/synthetic_exr.h"

#include <gtest/gtest.h>
#include <half.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

// Restores the decoder choice when a test ends.
class DecoderChoice {
public:
    explicit DecoderChoice(const char* value) { set(value); }
    ~DecoderChoice() { unsetenv("CRYPTOMATTE_DECODER"); }
    static void set(const char* value) {
        if (value) setenv("CRYPTOMATTE_DECODER", value, 1);
        else unsetenv("CRYPTOMATTE_DECODER");
    }
};

// Dense, varied ranks: every byte of every float differs between neighbours, so a wrong
// predictor, interleave or line offset shows.
SyntheticExr varied(Box data, Imf::Compression compression) {
    SyntheticExr spec;
    spec.display = {0, 0, 40, 99};
    spec.data = data;
    spec.compression = compression;
    spec.with_metadata(R"({"a": "e7e2f2b9"})");
    spec.pixel = [](int x, int y) {
        std::mt19937 rng(static_cast<unsigned>(x * 7919 + y * 104729));
        RankList ranks;
        for (int r = 0; r < 6; ++r)
            ranks.emplace_back(static_cast<Id>(rng()) & 0xff7fffffu,
                               std::uniform_real_distribution<float>(0.0f, 1.0f)(rng));
        return ranks;
    };
    return spec;
}

RankImage read_all(const fs::path& path, const char* decoder, int threads = 2) {
    DecoderChoice choice(decoder);
    const CryptomatteFile file = CryptomatteFile::open(path);
    return read_ranks(file, file.type("CryptoObject"), std::nullopt, threads);
}

bool fast_path_taken(const fs::path& path) {
    DecoderChoice choice(nullptr);
    const CryptomatteFile file = CryptomatteFile::open(path);
    const CryptomatteType& type = file.type("CryptoObject");
    std::vector<ChannelRef> channels;
    for (const Rank& rank : type.layout.ranks) {
        channels.push_back(rank.id);
        channels.push_back(rank.coverage);
    }
    return detail::ChunkDecoder::open(file, channels, type.data_window, 1).decoder != nullptr;
}

void expect_identical(const RankImage& a, const RankImage& b) {
    ASSERT_EQ(a.window(), b.window());
    ASSERT_EQ(a.planes().size(), b.planes().size());
    EXPECT_EQ(std::memcmp(a.planes().data(), b.planes().data(), a.planes().size() * sizeof(float)), 0);
}

std::string error_of(const fs::path& path, const char* decoder) {
    try {
        read_all(path, decoder);
    } catch (const Error& e) {
        return e.what();
    }
    return "no error";
}

struct Layout {
    const char* name;
    Imf::Compression compression;
    Box data;
    bool part_per_layer;
    bool fast;  // whether the fast path takes it
};

class ChunkDecoderLayouts : public ::testing::TestWithParam<Layout> {};

}  // namespace

TEST_P(ChunkDecoderLayouts, BitIdenticalToOpenExr) {
    const Layout& layout = GetParam();
    TempDir dir;
    SyntheticExr spec = varied(layout.data, layout.compression);
    spec.part_per_layer = layout.part_per_layer;
    const fs::path path = dir / "ranks.exr";
    write_exr(path, spec);
    EXPECT_EQ(fast_path_taken(path), layout.fast);

    const RankImage reference = read_all(path, "openexr");
    // Known values first, so both paths cannot agree on something wrong.
    const int x = layout.data.xmin + 1, y = layout.data.ymin + 2;
    const RankList expected = spec.pixel(x, y);
    EXPECT_EQ(reference.id_at(x, y, 3), expected[3].first);
    EXPECT_EQ(reference.coverage_at(x, y, 5), expected[5].second);
    for (int threads : {1, 2, 3}) {
        SCOPED_TRACE(threads);
        expect_identical(read_all(path, nullptr, threads), reference);
    }
}

INSTANTIATE_TEST_SUITE_P(
    Compressions, ChunkDecoderLayouts,
    ::testing::Values(
        // 41 columns: rows of floats that are not a multiple of the 16-byte vectors.
        Layout{"zip", Imf::ZIP_COMPRESSION, {0, 0, 40, 99}, false, true},
        Layout{"zips", Imf::ZIPS_COMPRESSION, {0, 0, 40, 99}, false, true},
        Layout{"none", Imf::NO_COMPRESSION, {0, 0, 40, 99}, false, true},
        // A data window inside the display window, starting off a chunk and a block boundary.
        Layout{"zip_cropped", Imf::ZIP_COMPRESSION, {3, 5, 38, 90}, false, true},
        Layout{"zip_part_per_layer", Imf::ZIP_COMPRESSION, {0, 0, 40, 99}, true, true},
        // PIZ and RLE through OpenEXRCore's decompression, with a cropped window and parts.
        Layout{"piz", Imf::PIZ_COMPRESSION, {0, 0, 40, 99}, false, true},
        Layout{"rle", Imf::RLE_COMPRESSION, {0, 0, 40, 99}, false, true},
        Layout{"piz_cropped", Imf::PIZ_COMPRESSION, {3, 5, 38, 90}, false, true},
        Layout{"rle_part_per_layer", Imf::RLE_COMPRESSION, {0, 0, 40, 99}, true, true},
        // The other compressions are OpenEXR's to read (B44 stores float channels as they are).
        Layout{"b44_falls_back", Imf::B44_COMPRESSION, {0, 0, 40, 99}, false, false}),
    [](const ::testing::TestParamInfo<Layout>& info) { return std::string(info.param.name); });

TEST(ChunkDecoder, ZipThroughOpenExrCoreAsA32BuildDecodesIt) {
    // CRYPTOMATTE_ZIP=openexr: past the seam (exr/zip_seam.h), OpenEXRCore inflates ZIP chunks.
    TempDir dir;
    for (const auto& [compression, name] : {std::pair{Imf::ZIP_COMPRESSION, "zip"}, std::pair{Imf::ZIPS_COMPRESSION, "zips"}}) {
        SCOPED_TRACE(name);
        write_exr(dir / "ranks.exr", varied({3, 5, 38, 90}, compression));
        const RankImage reference = read_all(dir / "ranks.exr", "openexr");
        setenv("CRYPTOMATTE_ZIP", "openexr", 1);
        const bool fast = fast_path_taken(dir / "ranks.exr");
        const RankImage through_core = read_all(dir / "ranks.exr", nullptr, 2);
        unsetenv("CRYPTOMATTE_ZIP");
        EXPECT_TRUE(fast);
        expect_identical(through_core, reference);
    }
}

TEST(ChunkDecoder, TiledFilesFallBack) {
    TempDir dir;
    SyntheticExr spec = varied({0, 0, 40, 99}, Imf::ZIP_COMPRESSION);
    spec.tiled = true;
    write_exr(dir / "tiled.exr", spec);
    EXPECT_FALSE(fast_path_taken(dir / "tiled.exr"));
    expect_identical(read_all(dir / "tiled.exr", nullptr), read_all(dir / "tiled.exr", "openexr"));
}

TEST(ChunkDecoder, TurnedOffByTheEnvironment) {
    TempDir dir;
    write_exr(dir / "ranks.exr", varied({0, 0, 40, 99}, Imf::ZIP_COMPRESSION));
    DecoderChoice choice("openexr");
    EXPECT_FALSE(detail::chunk_decoder_enabled());
    const CryptomatteFile file = CryptomatteFile::open(dir / "ranks.exr");
    EXPECT_EQ(detail::ChunkDecoder::open(file, {file.type("CryptoObject").layout.ranks[0].id},
                                         file.type("CryptoObject").data_window, 1)
                  .decline,
              "turned-off");
}

TEST(ChunkDecoder, FilesInMemory) {
    TempDir dir;
    write_exr(dir / "ranks.exr", varied({0, 0, 40, 99}, Imf::ZIP_COMPRESSION));
    std::ifstream in(dir / "ranks.exr", std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    DecoderChoice choice(nullptr);
    const CryptomatteFile file = CryptomatteFile::open_memory(bytes, "ranks.exr");
    const CryptomatteType& type = file.type("CryptoObject");
    EXPECT_NE(detail::ChunkDecoder::open(file, {type.layout.ranks[0].id}, type.data_window, 1).decoder, nullptr);
    expect_identical(read_ranks(file, type, std::nullopt, 2), read_all(dir / "ranks.exr", "openexr"));
}

TEST(CoreReadContext, OnePerOpenedFileSharedByItsReaders) {
    TempDir dir;
    write_exr(dir / "ranks.exr", varied({0, 0, 40, 99}, Imf::ZIP_COMPRESSION));
    DecoderChoice choice(nullptr);
    const CryptomatteFile file = CryptomatteFile::open(dir / "ranks.exr");
    const auto& core = detail::core_context(file);
    ASSERT_NE(core, nullptr);
    const long before = core.use_count();
    {
        // Two decoders over the same file read through its one context; no new one is opened.
        const CryptomatteType& type = file.type("CryptoObject");
        auto a = detail::ChunkDecoder::open(file, {type.layout.ranks[0].id}, type.data_window, 0);
        auto b = detail::ChunkDecoder::open(file, {type.layout.ranks[0].coverage}, type.data_window, 0);
        ASSERT_NE(a.decoder, nullptr);
        ASSERT_NE(b.decoder, nullptr);
        EXPECT_EQ(core.use_count(), before + 2);
    }
    EXPECT_EQ(core.use_count(), before);
    // A file OpenEXRCore cannot read has none, and its decoders decline saying so.
    {
        std::ofstream(dir / "not.exr") << "not an EXR";
        EXPECT_EQ(detail::CoreReadContext::open(dir / "not.exr"), nullptr);
    }
    // Copies of a file share it.
    const CryptomatteFile copy = file;
    EXPECT_EQ(detail::core_context(copy), core);
}

TEST(ChunkDecoder, DamagedChunksGiveOpenExrsError) {
    for (const auto& [compression, label] : {std::pair{Imf::ZIP_COMPRESSION, "zip"}, std::pair{Imf::PIZ_COMPRESSION, "piz"},
                                             std::pair{Imf::RLE_COMPRESSION, "rle"}}) {
        SCOPED_TRACE(label);
        TempDir dir;
        const fs::path good = dir / "ranks.exr";
        write_exr(good, varied({0, 0, 40, 99}, compression));
        std::ifstream in(good, std::ios::binary);
        std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};

        // Flip bytes inside the last chunk's compressed data, and cut the file in its pixels.
        std::string flipped = bytes;
        for (std::size_t i = flipped.size() - 200; i < flipped.size() - 150; ++i) flipped[i] = static_cast<char>(~flipped[i]);
        std::ofstream(dir / "flipped.exr", std::ios::binary) << flipped;
        std::ofstream(dir / "cut.exr", std::ios::binary) << bytes.substr(0, bytes.size() - 100);

        // A cut file is an error for both. Flipped ZIP data fails its checksum; flipped PIZ and
        // RLE data may decode to other pixels without an error in OpenEXR's reader: then the
        // fast path must give exactly those pixels, never an error or pixels of its own.
        for (const char* name : {"flipped.exr", "cut.exr"}) {
            SCOPED_TRACE(name);
            const std::string reference = error_of(dir / name, "openexr");
            EXPECT_EQ(error_of(dir / name, nullptr), reference);
            if (std::string(name) == "cut.exr" || compression == Imf::ZIP_COMPRESSION)
                EXPECT_NE(reference.find("cannot read pixels in rows"), std::string::npos) << reference;
            if (reference == "no error") expect_identical(read_all(dir / name, nullptr), read_all(dir / name, "openexr"));
        }
    }
}

TEST(ChunkDecoder, PsyopSamplesBitIdentical) {
    // The bundled copies (samples/psyop), so this runs from a bare clone.
    const fs::path dir = kSamples;
    int compared = 0;
    for (const auto& entry : fs::recursive_directory_iterator(dir)) {
        if (entry.path().extension() != ".exr") continue;
        SCOPED_TRACE(entry.path().string());
        RankImage fast, reference;
        {
            DecoderChoice choice(nullptr);
            const CryptomatteFile file = CryptomatteFile::open(entry.path());
            for (const CryptomatteType& type : file.types()) {
                if (!type.usable()) continue;
                fast = read_ranks(file, type, std::nullopt, 2);
                DecoderChoice::set("openexr");
                reference = read_ranks(file, type, std::nullopt, 2);
                DecoderChoice::set(nullptr);
                expect_identical(fast, reference);
                ++compared;
            }
        }
    }
    EXPECT_GE(compared, 5);
}

TEST(RankImageReader, BandsDecodedInPlaceEqualOneRead) {
    TempDir dir;
    // A data window off the chunk grid, so bands start and end inside chunks.
    const Box data{3, 5, 38, 90};
    write_exr(dir / "ranks.exr", varied(data, Imf::ZIP_COMPRESSION));
    for (const char* decoder : {static_cast<const char*>(nullptr), "openexr"}) {
        SCOPED_TRACE(decoder ? decoder : "fast");
        DecoderChoice choice(decoder);
        const CryptomatteFile file = CryptomatteFile::open(dir / "ranks.exr");
        const CryptomatteType& type = file.type("CryptoObject");
        const RankImage whole = read_ranks(file, type, type.data_window, 2);
        RankImageReader reader(file, type, 2);
        EXPECT_EQ(reader.image().window(), data);
        reader.read(40, 60);
        reader.read(0, 12);  // clipped to the data window: rows 5 to 12
        // Rows not read yet are still ID 0, coverage 0; rows read are the file's.
        EXPECT_EQ(reader.image().id_at(10, 30, 0), 0u);
        EXPECT_EQ(reader.image().coverage_at(10, 30, 5), 0.0f);
        EXPECT_EQ(reader.image().id_at(10, 50, 0), whole.id_at(10, 50, 0));
        EXPECT_EQ(reader.image().id_at(10, 12, 4), whole.id_at(10, 12, 4));
        reader.read(13, 39);
        reader.read(61, 200);
        expect_identical(reader.release(), whole);
        // A region narrower than the data window is copied out of whole rows: the same pixels.
        const Box inner{10, 20, 30, 70};
        expect_identical(read_ranks(file, type, inner, 2), whole.cropped(inner));
    }
}

TEST(ZeroedFloats, RankImagesStartAsZerosAndCopyWhole) {
    // 64 MB: calloc's fresh pages, in huge pages where the kernel agrees.
    const std::size_t count = std::size_t{16} << 20;
    const detail::ZeroedFloats zeros = detail::zeroed_floats(count);
    ASSERT_NE(zeros.get(), nullptr);
    EXPECT_TRUE(std::all_of(zeros.get(), zeros.get() + count, [](float v) { return v == 0.0f; }));
    EXPECT_EQ(detail::zeroed_floats(0), nullptr);

    // 2048 x 1024 pixels, 4 ranks: the same 64 MB as a RankImage's planes.
    RankImage big(Box{0, 0, 2047, 1023}, Box{0, 0, 2047, 1023}, 4);
    ASSERT_EQ(big.planes().size(), count);
    EXPECT_TRUE(std::all_of(big.planes().begin(), big.planes().end(), [](float v) { return v == 0.0f; }));
    big.planes()[123456] = 2.5f;
    RankImage copy = big;
    EXPECT_EQ(copy.planes()[123456], 2.5f);
    copy.planes()[123456] = 1.0f;
    EXPECT_EQ(big.planes()[123456], 2.5f);  // a copy, not a share
    RankImage moved = std::move(big);
    EXPECT_EQ(moved.planes()[123456], 2.5f);
    EXPECT_EQ(moved.planes().size(), count);
    // The image moved from is empty, not a window over nothing, and copies as such.
    EXPECT_TRUE(big.window().empty());
    EXPECT_EQ(big.rank_count(), 0u);
    EXPECT_TRUE(big.planes().empty());
    const RankImage copy_of_moved = big;
    EXPECT_TRUE(copy_of_moved.planes().empty());
    copy = moved;
    EXPECT_EQ(copy.planes()[123456], 2.5f);
    const RankImage none;
    EXPECT_TRUE(none.planes().empty());
    EXPECT_EQ(none.rank_count(), 0u);
}

// Half channels (the beauty renders write, half ranks read with --allow-half) take the fast
// path, converted to float exactly as OpenEXR's reader converts them, in every compression.
TEST(ChunkDecoder, HalfChannelsConvertedBitIdenticallyToOpenExr) {
    const Imf::Compression compressions[] = {Imf::ZIP_COMPRESSION, Imf::ZIPS_COMPRESSION, Imf::NO_COMPRESSION,
                                             Imf::PIZ_COMPRESSION, Imf::RLE_COMPRESSION};
    for (Imf::Compression compression : compressions) {
        SCOPED_TRACE(compression);
        TempDir dir;
        SyntheticExr spec = varied({0, 0, 40, 99}, compression);
        spec.rank_type = Imf::HALF;
        const fs::path path = dir / "half.exr";
        write_exr(path, spec);
        OpenOptions open;
        open.allow_half_ranks = true;
        const auto read = [&](const char* decoder) {
            DecoderChoice choice(decoder);
            const CryptomatteFile file = CryptomatteFile::open(path, open);
            AcceleratorLog log;
            RankImage ranks = read_ranks(file, file.type("CryptoObject"), std::nullopt, 2);
            const std::vector<AcceleratorReport> reports = log.reports(kChunkDecoder);
            EXPECT_EQ(reports.size(), 1u);
            EXPECT_EQ(reports.front().decline, decoder ? "turned-off" : "");
            return ranks;
        };
        const RankImage reference = read("openexr");
        // A known value: coverage 0.5 + ... as half, so both paths cannot agree on a wrong one.
        const float expected = float(half(spec.pixel(1, 2)[5].second));
        EXPECT_EQ(reference.coverage_at(1, 2, 5), expected);
        expect_identical(read(nullptr), reference);
    }
}

// The image's channels beside the ranks (read_image_channels) come through the chunk decoder
// too: the same pixels as OpenEXR's reader gives, and the log says which path ran.
TEST(ChunkDecoder, ImageChannelsBesideTheRanks) {
    TempDir dir;
    SyntheticExr spec = varied({0, 0, 40, 99}, Imf::ZIP_COMPRESSION);
    spec.extra_channels = {"R", "G", "B", "A"};
    spec.extra_value = 0.75f;
    const fs::path path = dir / "beauty.exr";
    write_exr(path, spec);
    const auto read = [&](const char* decoder) {
        DecoderChoice choice(decoder);
        const CryptomatteFile file = CryptomatteFile::open(path);
        AcceleratorLog log;
        FloatImage image = read_image_channels(file, {"R", "G", "B"}, 2);
        const std::vector<AcceleratorReport> reports = log.reports(kChunkDecoder);
        EXPECT_EQ(reports.size(), 1u);
        EXPECT_EQ(reports.front().decline, decoder ? "turned-off" : "");
        return image;
    };
    const FloatImage fast = read(nullptr);
    const FloatImage reference = read("openexr");
    ASSERT_EQ(fast.channels, (std::vector<std::string>{"R", "G", "B"}));
    ASSERT_EQ(fast.window, (Box{0, 0, 40, 99}));
    EXPECT_EQ(fast.at(7, 9, 1), 0.75f);
    for (std::size_t c = 0; c < 3; ++c)
        EXPECT_EQ(std::memcmp(fast.plane(c), reference.plane(c), fast.plane_size() * sizeof(float)), 0);
    // A channel the image lacks names itself.
    const CryptomatteFile file = CryptomatteFile::open(path);
    try {
        read_image_channels(file, {"Z"});
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()), path.string() + ": no image channel Z");
    }
}
