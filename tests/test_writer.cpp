// The Cryptomatte writer, read back through the decoder: every variant (suffixes, manifest
// hex, sidecars, parts, compressions, windows) must decode to exactly the ranks, keys and
// manifests written; half ranks must be refused; failures must leave nothing behind.
#include "support/fixtures.h"
#include "support/synthetic_exr.h"

#include "output/atomic_write.h"

#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/matte.h>
#include "metadata.h"
#include <cryptomatte/node.h>
#include "type_name.h"
#include <cryptomatte/rank_image.h>
#include <cryptomatte/writer.h>

#include <ImfChannelList.h>
#include <ImfHeader.h>
#include <ImfMultiPartInputFile.h>
#include <ImfStringAttribute.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>

#include <fstream>
#include <set>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

// obj45's hash has exponent 0 and obj520's exponent 255: the raw hash differs from the
// pixel ID exactly for them.
const std::vector<std::string> kNames = {"obj45", "obj520", "torus", "равнина",
                                         "with \"quote\", comma"};

const Box kDisplay{0, 0, 7, 5};
const Box kData{1, 2, 6, 4};

// Pixel (x, y), rank r: name (x + 2y + r) mod 5 with coverage 0.5^(r+1), IDs all distinct
// per pixel while r < 5.
RankImage make_ranks(std::size_t rank_count, const Box& window = kData) {
    RankImage ranks(window, kDisplay, rank_count);
    for (int y = window.ymin; y <= window.ymax; ++y)
        for (int x = window.xmin; x <= window.xmax; ++x)
            for (std::size_t r = 0; r < rank_count; ++r) {
                const std::size_t at = ranks.index(x, y);
                ranks.ids(r)[at] =
                    id_to_float(id_from_name(kNames[(x + 2 * y + r) % kNames.size()]));
                ranks.coverages(r)[at] = std::ldexp(1.0f, -int(r) - 1);
            }
    return ranks;
}

Manifest make_manifest() {
    Manifest m;
    for (const std::string& name : kNames) m.add(name, id_from_name(name));
    return m;
}

LoadedType make_type(const std::string& name, std::size_t rank_count) {
    return make_loaded_type(name, make_ranks(rank_count), make_manifest());
}

FloatImage make_beauty(const Box& window = kData) {
    FloatImage beauty(window, kDisplay, {"R", "G", "B", "A"});
    for (std::size_t c = 0; c < 4; ++c)
        for (std::size_t i = 0; i < beauty.plane_size(); ++i)
            beauty.plane(c)[i] = 0.1f * float(c) + 0.01f * float(i);
    return beauty;
}

std::set<std::string> folder_listing(const fs::path& folder) {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder)) names.insert(entry.path().filename());
    return names;
}

std::string header_string(const fs::path& file, int part, const std::string& attribute) {
    Imf::MultiPartInputFile in(file.c_str());
    const auto* value = in.header(part).findTypedAttribute<Imf::StringAttribute>(attribute);
    return value ? value->value() : std::string("(absent)");
}

const char* suffix_text(ChannelSuffixes s) {
    switch (s) {
        case ChannelSuffixes::UpperLetters: return "R";
        case ChannelSuffixes::LowerLetters: return "r";
        case ChannelSuffixes::Words: return "red";
    }
    return "?";
}

void expect_same_ranks(const RankImage& actual, const RankImage& expected) {
    ASSERT_EQ(actual.window(), expected.window());
    ASSERT_EQ(actual.display_window(), expected.display_window());
    ASSERT_EQ(actual.rank_count(), expected.rank_count());
    for (std::size_t i = 0; i < actual.planes().size(); ++i)
        ASSERT_EQ(id_from_float(actual.planes()[i]), id_from_float(expected.planes()[i]))
            << "value " << i;
}

}  // namespace

TEST(Writer, EveryVariantReadsBackExactly) {
    const char* compressions[] = {"zip", "none", "piz", "zips", "rle"};
    int variant = 0;
    for (ChannelSuffixes suffixes :
         {ChannelSuffixes::UpperLetters, ChannelSuffixes::LowerLetters, ChannelSuffixes::Words})
        for (ManifestHex hex : {ManifestHex::FloatBits, ManifestHex::RawHash})
            for (bool sidecar : {false, true})
                for (bool multi_part : {false, true}) {
                    CryptomatteWriteOptions options;
                    options.suffixes = suffixes;
                    options.manifest_hex = hex;
                    options.sidecar_manifests = sidecar;
                    options.multi_part = multi_part;
                    options.compression = compressions[variant++ % 5];
                    SCOPED_TRACE(fmt::format("suffix {}, {} hex, sidecar {}, multi-part {}, {}",
                                             suffix_text(suffixes),
                                             hex == ManifestHex::RawHash ? "raw" : "float", sidecar,
                                             multi_part, options.compression));
                    TempDir dir;
                    const fs::path path = dir / "shot.1001.exr";
                    // An odd rank count leaves the last layer with only R and G.
                    const std::vector<LoadedType> written = {make_type("CryptoObject", 3),
                                                             make_type("CryptoMaterial", 4)};
                    const FloatImage beauty = make_beauty();
                    write_cryptomatte_exr(path, written, &beauty, options);

                    const CryptomatteFile file = CryptomatteFile::open(path);
                    EXPECT_EQ(file.part_count(), multi_part ? 3 : 1);
                    ASSERT_EQ(file.types().size(), 2u);
                    for (const LoadedType& source : written) {
                        SCOPED_TRACE(source.name);
                        const CryptomatteType& type = file.type(source.name);
                        EXPECT_EQ(type.metadata.key, metadata_key_for(source.name));
                        EXPECT_EQ(type.metadata.hash, "MurmurHash3_32");
                        EXPECT_EQ(type.metadata.conversion, "uint32_to_float32");
                        EXPECT_EQ(type.compression, options.compression);
                        EXPECT_EQ(type.data_window, kData);
                        EXPECT_EQ(type.display_window, kDisplay);
                        ASSERT_EQ(type.rank_count(), source.ranks->rank_count());
                        const std::string suffix = suffix_text(suffixes);
                        EXPECT_EQ(type.layout.ranks[0].id.name,
                                  fmt::format("{}00.{}", source.name, suffix));
                        expect_same_ranks(read_ranks(file, type), *source.ranks);

                        EXPECT_EQ(type.manifest_source,
                                  sidecar ? ManifestSource::Sidecar : ManifestSource::Embedded);
                        if (sidecar) {
                            EXPECT_EQ(type.sidecar_path.filename(),
                                      fmt::format("shot.1001.{}.json", source.name));
                            EXPECT_EQ(*type.metadata.manif_file,
                                      fmt::format("shot.1001.{}.json", source.name));
                        }
                        ASSERT_EQ(type.manifest->size(), kNames.size());
                        for (const std::string& name : kNames)
                            EXPECT_EQ(type.manifest->find(name), id_from_name(name)) << name;

                        // Each name's matte, from the file, equals its coverage in memory.
                        for (const std::string& name : kNames) {
                            const FloatImage matte =
                                compute_matte(file, type, IdSet{*type.manifest->find(name)});
                            double expected = 0.0;
                            for (std::size_t r = 0; r < source.ranks->rank_count(); ++r)
                                for (std::size_t i = 0; i < source.ranks->plane_size(); ++i)
                                    if (id_from_float(source.ranks->ids(r)[i]) == id_from_name(name))
                                        expected += source.ranks->coverages(r)[i];
                            EXPECT_DOUBLE_EQ(matte.sum(), expected) << name;
                        }
                    }
                    // Nothing but the EXR and its sidecars.
                    std::set<std::string> expected_files = {"shot.1001.exr"};
                    if (sidecar)
                        expected_files.insert(
                            {"shot.1001.CryptoObject.json", "shot.1001.CryptoMaterial.json"});
                    EXPECT_EQ(folder_listing(dir.path()), expected_files);
                }
}

TEST(Writer, OddRankCountLeavesTheLastLayerIncomplete) {
    TempDir dir;
    const fs::path path = dir / "odd.exr";
    write_cryptomatte_exr(path, {make_type("CryptoObject", 5)});
    Imf::MultiPartInputFile in(path.c_str());
    std::vector<std::string> channels;
    for (auto c = in.header(0).channels().begin(); c != in.header(0).channels().end(); ++c)
        channels.push_back(c.name());
    EXPECT_EQ(channels,
              (std::vector<std::string>{"CryptoObject00.A", "CryptoObject00.B", "CryptoObject00.G",
                                        "CryptoObject00.R", "CryptoObject01.A", "CryptoObject01.B",
                                        "CryptoObject01.G", "CryptoObject01.R", "CryptoObject02.G",
                                        "CryptoObject02.R"}));
    EXPECT_EQ(CryptomatteFile::open(path).type("CryptoObject").rank_count(), 5u);
}

TEST(Writer, RawHashManifestsHoldTheHashAndDecodeToThePixelIds) {
    EXPECT_EQ(murmur3_32("obj45"), 0x00734d5cu);
    EXPECT_EQ(murmur3_32("obj520"), 0x7fbb01edu);
    TempDir dir;
    for (ManifestHex hex : {ManifestHex::FloatBits, ManifestHex::RawHash}) {
        const bool raw = hex == ManifestHex::RawHash;
        const fs::path path = dir / (raw ? "raw.exr" : "float.exr");
        CryptomatteWriteOptions options;
        options.manifest_hex = hex;
        write_cryptomatte_exr(path, {make_type("CryptoObject", 2)}, nullptr, options);

        const auto manifest = nlohmann::json::parse(header_string(
            path, 0, "cryptomatte/" + metadata_key_for("CryptoObject") + "/manifest"));
        EXPECT_EQ(manifest.at("obj45"), raw ? "00734d5c" : "00f34d5c");
        EXPECT_EQ(manifest.at("obj520"), raw ? "7fbb01ed" : "7f3b01ed");
        // Where the exponent is fine, both spellings agree.
        EXPECT_EQ(manifest.at("torus"), "f19c73fd");

        // The decoder's exponent fix brings raw hashes back to the pixel IDs.
        const CryptomatteFile file = CryptomatteFile::open(path);
        const CryptomatteType& type = file.type("CryptoObject");
        EXPECT_EQ(type.manifest->find("obj45"), 0x00f34d5cu);
        EXPECT_EQ(type.manifest->find("obj520"), 0x7f3b01edu);
        const Id obj45 = *type.manifest->find("obj45");
        EXPECT_GT(compute_matte(file, type, IdSet{obj45}).sum(), 0.0);
    }
}

TEST(Writer, SidecarsAreValidManifestsBesideTheExr) {
    TempDir dir;
    const fs::path path = dir / "beauty.0042.exr";
    CryptomatteWriteOptions options;
    options.sidecar_manifests = true;
    write_cryptomatte_exr(path, {make_type("CryptoAsset", 2)}, nullptr, options);
    const fs::path sidecar = dir / "beauty.0042.CryptoAsset.json";
    ASSERT_TRUE(fs::exists(sidecar));
    std::ifstream in(sidecar);
    const auto json = nlohmann::json::parse(in);
    EXPECT_EQ(json.size(), kNames.size());
    EXPECT_EQ(json.at("with \"quote\", comma"), id_to_hex(id_from_name("with \"quote\", comma")));
    const std::string key = metadata_key_for("CryptoAsset");
    EXPECT_EQ(header_string(path, 0, "cryptomatte/" + key + "/manif_file"),
              "beauty.0042.CryptoAsset.json");
    EXPECT_EQ(header_string(path, 0, "cryptomatte/" + key + "/manifest"), "(absent)");
}

TEST(Writer, HalfRanksAreWrittenAndRefusedByTheDecoder) {
    TempDir dir;
    const fs::path path = dir / "half.exr";
    CryptomatteWriteOptions options;
    options.half_ranks = true;
    write_cryptomatte_exr(path, {make_type("CryptoObject", 2)}, nullptr, options);

    const CryptomatteFile file = CryptomatteFile::open(path);
    ASSERT_EQ(file.types().size(), 1u);
    EXPECT_TRUE(file.types()[0].layout.has_half_ranks);
    EXPECT_FALSE(file.types()[0].usable());
    EXPECT_NE(error_text([&] { file.type("CryptoObject"); }).find("half float"), std::string::npos);

    OpenOptions allow;
    allow.allow_half_ranks = true;
    const CryptomatteFile anyway = CryptomatteFile::open(path, allow);
    EXPECT_TRUE(anyway.type("CryptoObject").usable());
    // Coverages of powers of two survive half; the IDs do not.
    const RankImage ranks = read_ranks(anyway, anyway.type("CryptoObject"));
    EXPECT_EQ(ranks.coverages(0)[0], 0.5f);
    EXPECT_NE(id_from_float(ranks.ids(0)[0]), id_from_float(make_ranks(2).ids(0)[0]));
}

TEST(Writer, MultiPartPutsBeautyAndEachTypeInItsOwnPart) {
    TempDir dir;
    const fs::path path = dir / "parts.exr";
    CryptomatteWriteOptions options;
    options.multi_part = true;
    const FloatImage beauty = make_beauty();
    write_cryptomatte_exr(path, {make_type("CryptoObject", 2), make_type("CryptoAsset", 1)},
                          &beauty, options);
    Imf::MultiPartInputFile in(path.c_str());
    ASSERT_EQ(in.parts(), 3);
    const auto channels = [&](int part) {
        std::vector<std::string> names;
        for (auto c = in.header(part).channels().begin(); c != in.header(part).channels().end();
             ++c)
            names.push_back(c.name());
        return names;
    };
    EXPECT_EQ(in.header(0).name(), "rgba");
    EXPECT_EQ(channels(0), (std::vector<std::string>{"A", "B", "G", "R"}));
    EXPECT_EQ(in.header(1).name(), "CryptoObject");
    EXPECT_EQ(channels(1), (std::vector<std::string>{"CryptoObject00.A", "CryptoObject00.B",
                                                     "CryptoObject00.G", "CryptoObject00.R"}));
    EXPECT_EQ(in.header(2).name(), "CryptoAsset");
    EXPECT_EQ(channels(2), (std::vector<std::string>{"CryptoAsset00.G", "CryptoAsset00.R"}));
    // The metadata is in every part, the same.
    const std::string name_key = "cryptomatte/" + metadata_key_for("CryptoAsset") + "/name";
    for (int p = 0; p < 3; ++p) EXPECT_EQ(header_string(path, p, name_key), "CryptoAsset");
    // No Cryptomatte attribute differs between the parts. (The decoder still warns that the
    // parts' own "name" attributes differ, which every multi-part file does.)
    const CryptomatteFile file = CryptomatteFile::open(path);
    for (const Warning& w : file.warnings())
        EXPECT_EQ(w.message.find("cryptomatte/"), std::string::npos) << w.text();
}

TEST(Writer, BeautyWindowsAndExtraAttributesAreKept) {
    TempDir dir;
    const fs::path path = dir / "attrs.exr";
    CryptomatteWriteOptions options;
    options.attributes = {{"render/samples", "4x4"}};
    const FloatImage beauty = make_beauty();
    write_cryptomatte_exr(path, {make_type("CryptoObject", 2)}, &beauty, options);
    EXPECT_EQ(header_string(path, 0, "render/samples"), "4x4");
    Imf::MultiPartInputFile in(path.c_str());
    EXPECT_EQ(in.header(0).dataWindow(), Imath::Box2i({1, 2}, {6, 4}));
    EXPECT_EQ(in.header(0).displayWindow(), Imath::Box2i({0, 0}, {7, 5}));
}

TEST(Writer, LossyAndUnknownCompressionsAreRefused) {
    TempDir dir;
    for (const char* lossy : {"dwaa", "dwab", "b44", "b44a", "pxr24"}) {
        CryptomatteWriteOptions options;
        options.compression = lossy;
        const std::string text = error_text([&] {
            write_cryptomatte_exr(dir / "lossy.exr", {make_type("CryptoObject", 2)}, nullptr,
                                  options);
        });
        EXPECT_NE(
            text.find(fmt::format("compression '{}' is lossy and would corrupt the IDs", lossy)),
            std::string::npos)
            << text;
    }
    CryptomatteWriteOptions options;
    options.compression = "lzma";
    EXPECT_NE(error_text([&] {
                  write_cryptomatte_exr(dir / "x.exr", {make_type("CryptoObject", 2)}, nullptr,
                                        options);
              }).find("unknown compression 'lzma'"),
              std::string::npos);
    EXPECT_TRUE(folder_listing(dir.path()).empty());
}

TEST(Writer, InputsAreNeverOverwritten) {
    TempDir dir;
    const fs::path input = dir / "scene.json";
    std::ofstream(input) << "{}";
    CryptomatteWriteOptions options;
    options.inputs = {input};
    EXPECT_EQ(error_text([&] {
                  write_cryptomatte_exr(input, {make_type("CryptoObject", 2)}, nullptr, options);
              }),
              input.string() + ": the output would overwrite an input; choose another path");

    // Nor by a sidecar: "x.CryptoObject.json" beside "x.exr".
    const fs::path sidecar_input = dir / "x.CryptoObject.json";
    std::ofstream(sidecar_input) << "{}";
    options.inputs = {sidecar_input};
    options.sidecar_manifests = true;
    EXPECT_NE(error_text([&] {
                  write_cryptomatte_exr(dir / "x.exr", {make_type("CryptoObject", 2)}, nullptr,
                                        options);
              }).find("would overwrite an input"),
              std::string::npos);
    EXPECT_FALSE(fs::exists(dir / "x.exr"));
    std::ifstream in(sidecar_input);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "{}");
}

TEST(Writer, FailuresLeaveTheOldFileAndNoTemporaries) {
    TempDir dir;
    const fs::path path = dir / "out.exr";
    std::ofstream(path) << "old";
    LoadedType small = make_type("CryptoMaterial", 2);
    small.ranks = std::make_shared<const RankImage>(make_ranks(2, Box{0, 0, 1, 1}));
    CryptomatteWriteOptions options;
    options.sidecar_manifests = true;
    EXPECT_EQ(
        error_text([&] {
            write_cryptomatte_exr(path, {make_type("CryptoObject", 2), small}, nullptr, options);
        }),
        path.string() + ": CryptoMaterial: the layers' windows differ");
    const FloatImage other_beauty = make_beauty(Box{0, 0, 7, 5});
    EXPECT_EQ(error_text([&] {
                  write_cryptomatte_exr(path, {make_type("CryptoObject", 2)}, &other_beauty);
              }),
              path.string() + ": beauty: the beauty's windows differ from the Cryptomatte layers'");
    EXPECT_EQ(error_text([&] {
                  write_cryptomatte_exr(
                      path, {make_type("CryptoObject", 2), make_type("CryptoObject", 2)});
              }),
              path.string() + ": CryptoObject: the type is given twice");
    // A long type name (its channels over 31 bytes: EXR's long-name flag) is written and read back.
    const std::string long_but_fits(120, 'L');
    write_cryptomatte_exr(dir / "long_fits.exr", {make_type(long_but_fits, 2)});
    EXPECT_EQ(CryptomatteFile::open(dir / "long_fits.exr").type(long_but_fits).layout.ranks.size(), 2u);
    fs::remove(dir / "long_fits.exr");
    // A type name too long for EXR's names: refused, never cut short by OpenEXR's writer.
    const std::string long_type(250, 'T');
    EXPECT_EQ(error_text([&] { write_cryptomatte_exr(dir / "long.exr", {make_type(long_type, 2)}); }),
              (dir / "long.exr").string() + ": the channel name '" + long_type +
                  "01.alpha' is 258 bytes; EXR names hold at most 255, and it is never cut short");
    EXPECT_EQ(error_text([&] { write_cryptomatte_exr(path, {}); }),
              path.string() + ": nothing to write: no Cryptomatte layers and no beauty");
    EXPECT_EQ(error_text([&] {
                  write_cryptomatte_exr(dir / "out.exr" / "x.exr", {make_type("CryptoObject", 2)});
              }).find("cannot make the output folder") != std::string::npos,
              true);
    EXPECT_EQ(folder_listing(dir.path()), std::set<std::string>{"out.exr"});
    std::ifstream in(path);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "old");
}

TEST(Writer, BeautyOnlyFilesHoldNoCryptomatte) {
    TempDir dir;
    const fs::path path = dir / "beauty.exr";
    const FloatImage beauty = make_beauty();
    write_cryptomatte_exr(path, {}, &beauty);
    Imf::MultiPartInputFile in(path.c_str());
    EXPECT_NE(in.header(0).channels().findChannel("A"), nullptr);
    EXPECT_NE(error_text([&] { CryptomatteFile::open(path); }).find("no Cryptomatte metadata"),
              std::string::npos);
}

// Issue 14: the format is the extension's, refused before any work when it cannot hold the
// output, and no message names the temporary file.
TEST(Writer, OutputFormatsByExtension) {
    EXPECT_EQ(output_format("a/b.EXR"), ImageFormat::Exr);
    EXPECT_EQ(output_format("b.png"), ImageFormat::Png);
    EXPECT_EQ(output_format("b.tiff"), ImageFormat::Tiff);
    const auto reason = [](const std::function<void()>& f) {
        try {
            f();
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(reason([] { output_format("x.foo"); }), "x.foo: unknown output extension .foo (use .exr, .png, .tif)");
    EXPECT_EQ(reason([] { check_output_format("k.png", "key", {44, true}); }), "k.png: key writes 44 channels; only .exr holds them");
    EXPECT_EQ(reason([] { check_output_format("a.png", "extract", {5}); }),
              "a.png: extract writes 5 channels; only .exr and .tif hold them");
    EXPECT_EQ(check_output_format("a.tif", "extract", {5}), ImageFormat::Tiff);
    EXPECT_EQ(reason([] {
                  write_cryptomatte_exr("c.png", {make_loaded_type("CryptoObject", RankImage(Box{0, 0, 1, 1}, Box{0, 0, 1, 1}, 1))});
              }),
              "c.png: a Cryptomatte image is written as EXR only; use .exr");
}

TEST(Writer, MessagesNeverNameTheTemporaryFile) {
    const std::filesystem::path target = "out/matte.foo";
    const std::filesystem::path temporary = detail::temporary_sibling(target);
    EXPECT_TRUE(temporary.filename().string().starts_with(".matte.tmp")) << temporary;
    const std::string raw = fmt::format("Could not find a format writer for \"{}\" (or \"{}\")", temporary.string(),
                                        temporary.filename().string());
    EXPECT_EQ(detail::hide_temporary(raw, temporary, target),
              "Could not find a format writer for \"out/matte.foo\" (or \"matte.foo\")");
}

// ---- Errors complete where they are made, and the one way outputs are committed.

TEST(Errors, CodesAndHostHintsAreSetWhereMadeAndKept) {
    const UnknownType unknown("f.exr", "crypto_typo", "no such Cryptomatte type");
    EXPECT_EQ(unknown.code(), "unknown-type");
    EXPECT_EQ(unknown.hint(), HostHint::ChooseType);
    const UnusableType half("f.exr", "CryptoObject", "rank channels are half float", TypeProblem::HalfRanks);
    EXPECT_EQ(half.code(), "half-ranks");
    EXPECT_EQ(half.hint(), HostHint::AllowHalfRanks);
    EXPECT_EQ(UnusableType("f", "T", "r", TypeProblem::UnsupportedHash).hint(), HostHint::None);
    // A copy with more context or another reason keeps what the error is.
    const Error moved = Error({}, "CryptoObject", "why", "bad-header", HostHint::ChooseType).with_context("g.exr");
    EXPECT_EQ(std::string(moved.what()), "g.exr: CryptoObject: why");
    EXPECT_EQ(moved.code(), "bad-header");
    EXPECT_EQ(moved.hint(), HostHint::ChooseType);
    const Error reworded = moved.with_reason("other");
    EXPECT_EQ(std::string(reworded.what()), "g.exr: CryptoObject: other");
    EXPECT_EQ(reworded.code(), "bad-header");
    // A parameter's problem keeps its two parts, for hosts that name the parameter themselves.
    const ParameterError bad("gamma", "'x' is not a number");
    EXPECT_EQ(std::string(bad.what()), "parameter 'gamma': 'x' is not a number");
    EXPECT_EQ(bad.problem(), "'x' is not a number");
    EXPECT_EQ(bad.code(), "bad-parameter");
}

TEST(Errors, AManifestWrittenToJsonNamesItsPlace) {
    Manifest manifest;
    manifest.add(std::string("bad\xff", 4), 1u);
    try {
        manifest.to_json({"out.exr", "CryptoObject"});
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "out.exr");
        EXPECT_EQ(e.type(), "CryptoObject");
        EXPECT_TRUE(e.reason().starts_with("cannot write manifest: name ")) << e.reason();
    }
}

TEST(AtomicOutput, CommitsByRenameAndLeavesNothingOnFailure) {
    TempDir dir;
    const fs::path target = dir / "out.exr";
    {
        detail::AtomicOutput output(target);
        EXPECT_EQ(output.temporary().parent_path(), dir.path());
        EXPECT_TRUE(output.temporary().filename().string().starts_with(".out.tmp"));
        std::ofstream(output.temporary()) << "whole";
        output.commit();
        EXPECT_TRUE(output.committed());
    }
    EXPECT_TRUE(fs::exists(target));
    // Dropped uncommitted: the temporary goes, the target is untouched.
    fs::path temporary;
    {
        detail::AtomicOutput output(target);
        temporary = output.temporary();
        std::ofstream(temporary) << "half";
    }
    EXPECT_FALSE(fs::exists(temporary));
    std::ifstream in(target);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "whole");
    // A failure while writing names the target, hides the temporary and keeps the code.
    detail::AtomicOutput output(target);
    const std::string hidden = output.temporary().string();
    try {
        output.write([&](const fs::path& t) {
            std::ofstream(t) << "partial";
            throw Error(t.string(), {}, "disk full writing " + t.string(), "no-space");
        });
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), target.string());
        EXPECT_EQ(e.reason(), "disk full writing " + target.string());
        EXPECT_EQ(e.code(), "no-space");
    }
    EXPECT_FALSE(fs::exists(hidden));
    EXPECT_FALSE(output.committed());
}
