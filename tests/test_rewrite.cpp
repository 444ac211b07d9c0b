// cryptomatte prune and the rewrite under it (cryptomatte/rewrite.h): manifests keep the names
// some pixel holds, everything else is copied bit for bit, and the inputs are never touched.
#include "support/fixtures.h"
#include "support/run_command.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/rewrite.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> names_of(const Manifest& m) {
    std::vector<std::string> out;
    for (const ManifestEntry& e : m.entries()) out.push_back(e.name);
    return out;
}

// Five names, of which the pixels hold a (left) and b (right); an AOV and attributes beside.
SyntheticExr five_names_two_held() {
    SyntheticExr spec;
    spec.with_metadata(manifest_of({"a", "b", "c", "d", "e"}));
    spec.pixel = [](int x, int) { return x < 4 ? RankList{{kA, 1.0f}} : RankList{{kB, 0.5f}, {kBackgroundId, 0.5f}}; };
    spec.extra_channels = {"R", "G", "B", "Z"};
    spec.attributes.push_back({"owner", "caf\xc3\xa9 pipeline"});
    return spec;
}

}  // namespace

TEST(Rewrite, HeldIdsAndKeptNames) {
    TempDir dir;
    write_exr(dir.path() / "in.exr", five_names_two_held());
    const CryptomatteFile file = CryptomatteFile::open(dir.path() / "in.exr");
    const CryptomatteType& type = file.type("CryptoObject");
    const IdSet held = held_ids(file, type);
    EXPECT_EQ(held, (IdSet{kA, kB}));
    EXPECT_EQ(names_of(keep_ids(*type.manifest, held)), (std::vector<std::string>{"a", "b"}));
}

TEST(Prune, KeepsHeldNamesAndEveryOtherByte) {
    TempDir dir;
    write_exr(dir.path() / "in.exr", five_names_two_held());
    const std::string before = file_bytes(dir.path() / "in.exr");
    const CommandResult r = cli({"prune", (dir.path() / "in.exr").string(), "-o", (dir.path() / "out.exr").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, (dir.path() / "out.exr").string() + ": CryptoObject: kept 2 of 5 names, dropped 3\n");
    EXPECT_EQ(file_bytes(dir.path() / "in.exr"), before);  // the input untouched

    const CryptomatteFile in = CryptomatteFile::open(dir.path() / "in.exr");
    const CryptomatteFile out = CryptomatteFile::open(dir.path() / "out.exr");
    EXPECT_EQ(names_of(*out.type("CryptoObject").manifest), (std::vector<std::string>{"a", "b"}));
    // Every channel (ranks, preview, AOVs) and the other attributes, bit for bit.
    const FloatImage a = read_image(dir.path() / "in.exr");
    const FloatImage b = read_image(dir.path() / "out.exr");
    ASSERT_EQ(a.channels, b.channels);
    ASSERT_EQ(a.window, b.window);
    EXPECT_EQ(a.channels.size(), 4u + 12u + 3u);  // R G B Z, three rank layers, the preview's RGB
    for (std::size_t c = 0; c < a.channels.size(); ++c)
        EXPECT_EQ(std::memcmp(a.plane(c), b.plane(c), a.plane_size() * sizeof(float)), 0) << a.channels[c];
    EXPECT_EQ(b.metadata.at("owner"), "caf\xc3\xa9 pipeline");
    EXPECT_EQ(out.types().front().compression, in.types().front().compression);

    // The proof: no name's matte differs, and the names only in the input are the dropped ones
    // (a warning, exit 3).
    const CommandResult d = cli({"diff", (dir.path() / "in.exr").string(), (dir.path() / "out.exr").string()});
    EXPECT_EQ(d.exit_code, 3) << d.out << d.err;
    EXPECT_NE(d.out.find("CryptoObject: warn, 0 of 5 names differ"), std::string::npos) << d.out;
    EXPECT_NE(d.out.find("only in " + (dir.path() / "in.exr").string() + ": c, d, e\n"), std::string::npos) << d.out;
}

TEST(Prune, ASidecarManifestGetsANewSidecarBesideTheOutput) {
    TempDir dir;
    fs::copy(kSamples / "sidecar_manifest.exr", dir.path() / "in.exr");
    fs::copy(kSamples / "sidecar_manifest.crypto_asset.json", dir.path() / "sidecar_manifest.crypto_asset.json");
    const CryptomatteFile original = CryptomatteFile::open(dir.path() / "in.exr");
    ASSERT_EQ(original.type("crypto_asset").manifest_source, ManifestSource::Sidecar);
    const std::string sidecar_before = file_bytes(dir.path() / "sidecar_manifest.crypto_asset.json");
    const CommandResult r = cli({"prune", (dir.path() / "in.exr").string(), "-o", (dir.path() / "out.exr").string(),
                                 "-l", "crypto_asset"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(file_bytes(dir.path() / "sidecar_manifest.crypto_asset.json"), sidecar_before);
    const CryptomatteFile out = CryptomatteFile::open(dir.path() / "out.exr");
    const CryptomatteType& type = out.type("crypto_asset");
    EXPECT_EQ(type.manifest_source, ManifestSource::Sidecar);
    EXPECT_EQ(type.sidecar_path.filename(), "out.crypto_asset.json");
    EXPECT_EQ(names_of(*type.manifest),
              names_of(keep_ids(*original.type("crypto_asset").manifest,
                                held_ids(original, original.type("crypto_asset")))));
    const CommandResult d =
        cli({"diff", (dir.path() / "in.exr").string(), (dir.path() / "out.exr").string(), "-l", "crypto_asset"});
    EXPECT_NE(d.out.find("crypto_asset: "), std::string::npos) << d.out;
    EXPECT_NE(d.out.find(fmt::format(" 0 of {} names differ", original.type("crypto_asset").manifest->size())),
              std::string::npos)
        << d.out;
}

TEST(Prune, ASequenceKeepsTheUnionInEveryFrame) {
    TempDir dir;
    SyntheticExr first = five_names_two_held();
    write_exr(dir.path() / "shot.1001.exr", first);
    SyntheticExr second = five_names_two_held();
    second.pixel = [](int, int) { return RankList{{kC, 1.0f}}; };
    write_exr(dir.path() / "shot.1002.exr", second);
    const CommandResult r = cli({"prune", (dir.path() / "shot.####.exr").string(), "-o",
                                 (dir.path() / "pruned.####.exr").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* frame : {"1001", "1002"}) {
        const CryptomatteFile out = CryptomatteFile::open(dir.path() / fmt::format("pruned.{}.exr", frame));
        EXPECT_EQ(names_of(*out.type("CryptoObject").manifest), (std::vector<std::string>{"a", "b", "c"})) << frame;
    }
    EXPECT_NE(r.out.find("pruned.1002.exr: CryptoObject: kept 3 of 5 names, dropped 2"), std::string::npos) << r.out;
}

TEST(Prune, RefusalsWriteNothing) {
    TempDir dir;
    write_exr(dir.path() / "in.exr", five_names_two_held());
    const CommandResult same = cli({"prune", (dir.path() / "in.exr").string(), "-o", (dir.path() / "in.exr").string()});
    EXPECT_EQ(same.exit_code, 1);
    EXPECT_NE(same.err.find("in.exr"), std::string::npos) << same.err;
    const CommandResult png = cli({"prune", (dir.path() / "in.exr").string(), "-o", (dir.path() / "out.png").string()});
    EXPECT_EQ(png.exit_code, 2) << png.err;
    const CommandResult layer = cli({"prune", (dir.path() / "in.exr").string(), "-o", (dir.path() / "out.exr").string(),
                                     "-l", "CryptoMaterial"});
    EXPECT_EQ(layer.exit_code, 1) << layer.err;
    EXPECT_FALSE(fs::exists(dir.path() / "out.exr"));
    EXPECT_FALSE(fs::exists(dir.path() / "out.png"));
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir.path())) ++files;
    EXPECT_EQ(files, 1u);  // no temporary left either
}

TEST(Prune, TiledMultiTypeArnoldFileCopiesItsTiles) {
    TempDir dir;
    const CommandResult r = cli({"prune", (kSamples / "multichannel.exr").string(), "-o",
                                 (dir.path() / "out.exr").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const CryptomatteFile in = CryptomatteFile::open(kSamples / "multichannel.exr");
    const CryptomatteFile out = CryptomatteFile::open(dir.path() / "out.exr");
    ASSERT_EQ(in.types().size(), out.types().size());
    for (const CryptomatteType& t : in.types())
        EXPECT_EQ(out.type(t.name()).manifest->size(), keep_ids(*t.manifest, held_ids(in, t)).size()) << t.name();
    const CommandResult d = cli({"diff", (kSamples / "multichannel.exr").string(), (dir.path() / "out.exr").string()});
    EXPECT_EQ(d.exit_code, 3) << d.out;  // names only in the input: the 107 dropped
    for (const char* line : {"crypto_asset: pass, 0 of 2 names differ", "crypto_material: pass, 0 of 4 names differ",
                             "crypto_object: warn, 0 of 407 names differ"})
        EXPECT_NE(d.out.find(line), std::string::npos) << d.out;
    EXPECT_NE(r.out.find("crypto_object: kept 300 of 407 names, dropped 107"), std::string::npos) << r.out;
}

TEST(Prune, WhatCannotBePrunedIsRefusedAndNothingWritten) {
    TempDir dir;
    const auto refused = [&](const SyntheticExr& spec, const std::vector<std::string>& extra) {
        write_exr(dir.path() / "in.exr", spec);
        std::vector<std::string> args{"prune", (dir.path() / "in.exr").string(), "-o", (dir.path() / "out.exr").string()};
        args.insert(args.end(), extra.begin(), extra.end());
        const CommandResult r = cli(args);
        EXPECT_EQ(r.exit_code, 1) << r.err;
        EXPECT_FALSE(fs::exists(dir.path() / "out.exr"));
        return r.err;
    };
    // A manifest that cannot be read would come out empty.
    SyntheticExr broken = five_names_two_held();
    broken.with_metadata("{\"a\":\"3f80");
    EXPECT_NE(refused(broken, {}).find("CryptoObject: its manifest cannot be read (manifest is not valid JSON at byte"),
              std::string::npos);
    // Half-float IDs match no name of the manifest.
    SyntheticExr half = five_names_two_held();
    half.rank_type = Imf::HALF;
    EXPECT_NE(refused(half, {"--allow-half"}).find("CryptoObject: rank channels are half float: their IDs cannot be "
                                                   "matched to the manifest's, so what the pixels hold is not known; "
                                                   "refused"),
              std::string::npos);
}

TEST(Prune, TwoKeysOfOneNameEachKeepTheirOwnManifest) {
    TempDir dir;
    SyntheticExr spec = five_names_two_held();
    spec.attributes.push_back({"cryptomatte/bbbbbbb/name", "CryptoObject"});
    spec.attributes.push_back({"cryptomatte/bbbbbbb/hash", "MurmurHash3_32"});
    spec.attributes.push_back({"cryptomatte/bbbbbbb/conversion", "uint32_to_float32"});
    spec.attributes.push_back({"cryptomatte/bbbbbbb/manifest", manifest_of({"b", "d"})});
    // A manif_file beside the embedded manifest would name the old list: it is dropped.
    spec.attributes.push_back({"cryptomatte/abc1234/manif_file", "old.json"});
    write_exr(dir.path() / "in.exr", spec);
    const CommandResult r = cli({"prune", (dir.path() / "in.exr").string(), "-o", (dir.path() / "out.exr").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const CryptomatteFile out = CryptomatteFile::open(dir.path() / "out.exr");
    std::map<std::string, std::vector<std::string>> by_key;
    for (const CryptomatteType& t : out.types()) by_key[t.metadata.key] = names_of(*t.manifest);
    EXPECT_EQ(by_key["abc1234"], (std::vector<std::string>{"a", "b"}));
    EXPECT_EQ(by_key["bbbbbbb"], (std::vector<std::string>{"b"}));
    EXPECT_EQ(read_image(dir.path() / "out.exr").metadata.count("cryptomatte/abc1234/manif_file"), 0u);
}
