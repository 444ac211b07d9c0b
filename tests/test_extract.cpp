// Extraction straight from a file (cryptomatte/extract.h): the matte of a selection and
// Decryptomatte's channels written to files, streamed or one file per name, with their
// provenance; and errors and warnings that name the file and type where they are made.
#include "support/synthetic_exr.h"

#include <cryptomatte/extract.h>
#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/nodes/decryptomatte.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

const Id kA = id_from_name("a");
const Id kB = id_from_name("b");

std::string error_text(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

// 8x6: left half a 0.75 / b 0.25, right half b 1.0.
fs::path write_sample(const TempDir& dir) {
    SyntheticExr spec;
    spec.pixel = [](int x, int) -> RankList {
        if (x < 4) return {{kA, 0.75f}, {kB, 0.25f}};
        return {{kB, 1.0f}};
    };
    spec.with_metadata(R"({"a":")" + id_to_hex(kA) + R"(","b":")" + id_to_hex(kB) + R"("})");
    write_exr(dir / "s.exr", spec);
    return dir / "s.exr";
}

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
    write_decrypt(file, type, channels, dir / "all.exr");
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
    stream_decrypt(file, type, channels, {}, [&](const FloatImage& band) {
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
    write_decrypt(file, type, channels, pattern);
    const FloatImage b = read_image(files[1]);
    ASSERT_EQ(b.channels.size(), 1u);
    EXPECT_NEAR(b.sum(0), 24 * 0.25 + 24 * 1.0, 1e-3);  // 16-bit PNG
}

TEST(Extract, RefusesWhatItCannotDoBeforeAnyOutput) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(write_sample(dir));
    const CryptomatteType& type = file.type("");
    const std::string where = file.path().string() + ": CryptoObject: ";
    EXPECT_EQ(error_text([&] { write_decrypt(file, type, {}, dir / "none.exr"); }), where + "nothing selected");
    // Five channels do not fit in a PNG; the EXR that is read is never overwritten.
    Manifest five;
    for (const char* name : {"a", "b", "c", "d", "e"}) five.add(name, id_from_name(name));
    EXPECT_EQ(error_text([&] { write_decrypt(file, type, plan_all(five), dir / "x.png", {}, {}, "decrypt"); }),
              (dir / "x.png").string() + ": decrypt writes 5 channels; only .exr and .tif hold them");
    EXPECT_NE(error_text([&] { write_decrypt(file, type, plan_all(*type.manifest), file.path()); }), "(no error)");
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
