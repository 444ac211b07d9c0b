// The pipeline commands: names, pick, extract --all/--split, decrypt, preview, lint, key,
// encrypt, and sequences with bad frames. JSON outputs are parsed, not grepped.
#include "support/fixtures.h"
#include "support/run_command.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/id.h>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double channel_sum(const fs::path& path, const std::string& channel) {
    OIIO::ImageBuf image(path.string());
    const int c = image.spec().channelindex(channel);
    EXPECT_GE(c, 0) << channel << " in " << path;
    return OIIO::ImageBufAlgo::computePixelStats(image).sum.at(static_cast<std::size_t>(c));
}

// Frames whose manifests differ: frame f holds names "obj<f>" and "common".
void write_sequence(const TempDir& dir, const std::vector<int>& frames, int ranks = 6) {
    for (int f : frames) {
        const std::string own = "obj" + std::to_string(f);
        SyntheticExr spec;
        spec.rank_count = ranks;
        spec.pixel = [own](int x, int) -> RankList {
            return x < 4 ? RankList{{id_from_name(own), 1.0f}} : RankList{{id_from_name("common"), 1.0f}};
        };
        spec.with_metadata("{\"" + own + "\":\"" + id_to_hex(id_from_name(own)) + "\",\"common\":\"" +
                           id_to_hex(id_from_name("common")) + "\"}");
        write_exr(dir / ("shot." + std::to_string(f) + ".exr"), spec);
    }
}

}  // namespace

TEST(CliNames, TextCountAndJson) {
    const CommandResult all = cli({"names", kCornell});
    ASSERT_EQ(all.exit_code, 0) << all.err;
    EXPECT_NE(all.out.find("5def0d04  has_*_asterisk\n"), std::string::npos) << all.out;
    const CommandResult count = cli({"names", kCornell, "*rect*", "--count"});
    EXPECT_EQ(count.out, "2\n");
    const CommandResult excluded = cli({"names", kCornell, "*asterisk, -has_n*", "--json"});
    const json j = json::parse(excluded.out);
    ASSERT_EQ(j["files"][0]["count"], 1);
    EXPECT_EQ(j["files"][0]["names"][0]["name"], "has_*_asterisk");
    EXPECT_EQ(j["files"][0]["names"][0]["hex"], "5def0d04");
    EXPECT_EQ(j["files"][0]["layer"], "uCryptoWildcard");
    EXPECT_TRUE(j["files"][0]["frame"].is_null());
    // --type is --layer by the spec's name (issue 16).
    const CommandResult by_type = cli({"names", kMulti, "--type", "crypto_asset", "--count"});
    EXPECT_EQ(by_type.exit_code, 0) << by_type.err;
    EXPECT_EQ(by_type.out, cli({"names", kMulti, "--layer", "crypto_asset", "--count"}).out);
    // Without -l, every type is listed (issue 14; test_cli_no_silent.cpp has the details).
    const CommandResult every_type = cli({"names", kMulti, "--count"});
    EXPECT_EQ(every_type.exit_code, 0) << every_type.err;
    EXPECT_EQ(every_type.out, "413\n");
}

TEST(CliNames, StatsAndVisibleNames) {
    // INTEROP.md's known sum of has_*_asterisk's matte is its area.
    const CommandResult stats = cli({"names", kCornell, R"(has_\*_asterisk)", "--stats"});
    ASSERT_EQ(stats.exit_code, 0) << stats.err;
    EXPECT_EQ(stats.out,
              "id           pixels           area        top  bbox                 name\n"
              "5def0d04      38872     37868.6224      37872  547,273,710,520      has_*_asterisk\n");
    const json one = json::parse(cli({"names", kCornell, R"(has_\*_asterisk)", "--stats", "--json"}).out)["files"][0];
    ASSERT_EQ(one["names"].size(), 1u);
    EXPECT_NEAR(one["names"][0]["area"].get<double>(), 37868.6224, 1e-4);
    EXPECT_EQ(one["names"][0]["pixels"], 38872);
    EXPECT_EQ(one["names"][0]["top_pixels"], 37872);
    EXPECT_EQ(one["names"][0]["bbox"], json::array({547, 273, 710, 520}));
    // A real render's manifest lists names no pixel holds: 300 of crypto_object's 407 are seen.
    EXPECT_EQ(cli({"names", kMulti, "-l", "crypto_object", "--count"}).out, "407\n");
    EXPECT_EQ(cli({"names", kMulti, "-l", "crypto_object", "--visible", "--count"}).out, "300\n");

    // A sequence: the union over its frames, once, with how many frames hold each name; frame 2
    // holds sphere_*_1, frame 1 does not.
    TempDir dir;
    fs::copy_file(kCornell, dir / "shot.0001.exr");
    fs::copy_file(kSamples / "second_frame/cornellBox_CryptoWildcard.0002.exr", dir / "shot.0002.exr");
    const std::string pattern = (dir / "shot.####.exr").string();
    const CommandResult both = cli({"names", pattern, "sphere*", "--visible"});
    ASSERT_EQ(both.exit_code, 0) << both.err;
    EXPECT_EQ(both.out,
              "dc3eddb5  uCryptoWildcard        1  sphere_*_1\n"
              "86de553a  uCryptoWildcard        1  sphere_?_2\n");
    const json j = json::parse(cli({"names", pattern, "--visible", "--json"}).out);
    ASSERT_EQ(j["files"].size(), 2u);
    EXPECT_EQ(j["files"][0]["count"], 7);
    EXPECT_EQ(j["files"][1]["count"], 7);
    ASSERT_EQ(j["visible"].size(), 8u);
    std::map<std::string, int> frames;
    double asterisk_area = 0;
    for (const json& v : j["visible"]) {
        frames[v["name"]] = v["frames"];
        if (v["name"] == "has_*_asterisk") asterisk_area = v["area"];
    }
    EXPECT_EQ(frames["sphere_*_1"], 1);
    EXPECT_EQ(frames["sphere_?_2"], 1);
    EXPECT_EQ(frames["has_*_asterisk"], 2);
    // Summed over the frames: frame 1's area and frame 2's.
    const double second = json::parse(cli({"names", (dir / "shot.0002.exr").string(), R"(has_\*_asterisk)", "--stats",
                                           "--json"}).out)["files"][0]["names"][0]["area"];
    EXPECT_NEAR(asterisk_area, 37868.6224 + second, 1e-3);
}

TEST(CliNames, TreeByNamespace) {
    const CommandResult tree = cli({"names", kMulti, "-l", "crypto_material", "--tree"});
    ASSERT_EQ(tree.exit_code, 0) << tree.err;
    EXPECT_EQ(tree.out,
              "/shop  (4 names)\n"
              "  /mat1  (1 name)\n"
              "    /standard_surface1  ff43f211\n"
              "  /mat2  (1 name)\n"
              "    /standard_surface1  33fa0e82\n"
              "  /mat3  (2 names)\n"
              "    /standard_surface1  0247c000\n"
              "    /standard_surface1_3  f5809b3a\n");
    // With --stats, each node's figures are its names' own, added.
    const CommandResult stats = cli({"names", kMulti, "-l", "crypto_material", "/shop/mat3*", "--tree", "--stats"});
    EXPECT_NE(stats.out.find("  /mat3  (2 names)  pixels 4337 area 2639.2884 top 3579 bbox 0,11,127,121\n"),
              std::string::npos)
        << stats.out;
    // JSON nests; the separators can be set.
    const json j = json::parse(cli({"names", kMulti, "-l", "crypto_object", "/obj/box*", "--tree", "--json"}).out);
    const json& root = j["files"][0]["trees"][0];
    EXPECT_EQ(root["type"], "crypto_object");
    EXPECT_EQ(root["names"], 1);
    const json& leaf = root["children"][0]["children"][0]["children"][0]["children"][0];  // /obj /box :polygons :1
    EXPECT_EQ(leaf["path"], "/obj/box:polygons:1");
    EXPECT_EQ(leaf["label"], ":1");
    EXPECT_EQ(leaf["name"], true);
    EXPECT_EQ(leaf["hex"], "9d416418");
    const CommandResult slash_only = cli({"names", kMulti, "-l", "crypto_object", "/obj/box*", "--tree", "--separators", "/"});
    EXPECT_EQ(slash_only.out, "/obj  (1 name)\n  /box:polygons:1  9d416418\n");
    EXPECT_EQ(cli({"names", kMulti, "--separators", "/"}).exit_code, 2);  // only with --tree
    const CommandResult not_ascii = cli({"names", kMulti, "--tree", "--separators", "/\xc3\xa9"});
    EXPECT_EQ(not_ascii.exit_code, 2);
    EXPECT_NE(not_ascii.err.find("must be ASCII: a byte of a UTF-8 character would split the character"),
              std::string::npos)
        << not_ascii.err;
}

TEST(CliPick, NukeAndDisplayCoordinates) {
    const CommandResult nuke = cli({"pick", kCornell, "600", "150", "--nuke", "--json"});
    ASSERT_EQ(nuke.exit_code, 0) << nuke.err;
    const json j = json::parse(nuke.out)["files"][0];
    EXPECT_EQ(j["y"], 389);
    EXPECT_EQ(j["ranks"].size(), 6u);
    EXPECT_EQ(j["ranks"][0]["names"][0], "has_*_asterisk");
    EXPECT_EQ(j["ranks"][0]["coverage"], 1.0);
    EXPECT_EQ(j["ranks"][0]["hex"], "5def0d04");
    const CommandResult text = cli({"pick", kCornell, "350", "389"});
    EXPECT_NE(text.out.find("sphere_?_2"), std::string::npos) << text.out;
    const CommandResult outside = cli({"pick", kCornell, "100", "389"});
    EXPECT_EQ(outside.out, kCornell + ": uCryptoWildcard at (100, 389): outside the data window "
                                      "(nothing stored)\n");
    const CommandResult beyond = cli({"pick", kCornell, "5000", "0", "--json"});
    EXPECT_FALSE(json::parse(beyond.out)["files"][0]["inside_display_window"].get<bool>());
}

TEST(CliExtract, AllSplitAndDecrypt) {
    TempDir dir;
    const CommandResult all = cli({"extract", kCornell, "--all", "-o", (dir / "all.exr").string()});
    ASSERT_EQ(all.exit_code, 0) << all.err;
    OIIO::ImageBuf image((dir / "all.exr").string());
    EXPECT_EQ(image.spec().nchannels, 7);
    EXPECT_EQ(image.spec().get_string_attribute("decryptomatte/channel/Rect____right"), "Rect_[]_right");
    EXPECT_NEAR(channel_sum(dir / "all.exr", "has_n_asterisk"), 105228.7475, 2e-2);
    EXPECT_NEAR(channel_sum(dir / "all.exr", "sphere___2"), 12589.8812, 2e-2);

    const CommandResult split = cli({"extract", kCornell, "-s", "*Rect*", "--split", "-o",
                                     (dir / "m.{name}.exr").string()});
    ASSERT_EQ(split.exit_code, 0) << split.err;
    EXPECT_NEAR(channel_sum(dir / "m.Rect___left.exr", "A"), 60322.0764, 2e-2);
    EXPECT_NEAR(channel_sum(dir / "m.Rect____right.exr", "A"), 51411.4461, 2e-2);

    const CommandResult decrypt = cli({"decrypt", kMulti, "--layer", "crypto_asset", "--all", "-o",
                                       (dir / "assets.exr").string()});
    ASSERT_EQ(decrypt.exit_code, 0) << decrypt.err;
    OIIO::ImageBuf assets((dir / "assets.exr").string());
    EXPECT_EQ(assets.spec().channelnames, (std::vector<std::string>{"ball_asset", "toroidal_asset"}));
}

TEST(CliPreviewAndKey, NodesFromTheCommandLine) {
    TempDir dir;
    const CommandResult preview = cli({"preview", kCornell, "-o", (dir / "p.png").string(), "-s", "sphere*"});
    ASSERT_EQ(preview.exit_code, 0) << preview.err;
    OIIO::ImageBuf png((dir / "p.png").string());
    EXPECT_EQ(png.spec().nchannels, 3);
    EXPECT_EQ(png.spec().width, 960);

    const fs::path params = dir / "keyer.json";
    std::ofstream(params) << R"({"matte_list": "\"has_\\*_asterisk\"", "preview": "none"})";
    const CommandResult key = cli({"key", kCornell, "--params", params.string(), "--output-channel", "matte",
                                   "-o", (dir / "k.exr").string()});
    ASSERT_EQ(key.exit_code, 0) << key.err;
    EXPECT_NEAR(channel_sum(dir / "k.exr", "matte"), 37868.6224, 2e-2);
    OIIO::ImageBuf keyed((dir / "k.exr").string());
    EXPECT_GE(keyed.spec().channelindex("uCryptoWildcard00.R"), 0);  // kept by default
    EXPECT_GE(keyed.spec().channelindex("diffuse.R"), 0);            // the image passes through

    const CommandResult removed = cli({"key", kCornell, "-s", "sphere*", "--remove-channels", "--matte-only",
                                       "-o", (dir / "r.exr").string()});
    ASSERT_EQ(removed.exit_code, 0) << removed.err;
    OIIO::ImageBuf plain((dir / "r.exr").string());
    EXPECT_LT(plain.spec().channelindex("uCryptoWildcard00.R"), 0);
    EXPECT_EQ(plain.spec().get_string_attribute("cryptomatte/2ae4678/name"), "");
    EXPECT_NEAR(channel_sum(dir / "r.exr", "R"), channel_sum(dir / "r.exr", "A"), 1e-6);

    const CommandResult bad = cli({"key", kCornell, "--preview", "sepia", "-o", (dir / "x.exr").string()});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_EQ(bad.err, "cryptomatte: error: key: --preview: 'sepia' is not one of: colors, edges, none; see "
                       "'cryptomatte key --help'\n");
}

TEST(CliPreviewAndKey, TypesThatCannotBeDecodedAreNotDroppedSilently) {
    // CryptoObject decodes; CryptoMaterial names an unknown hash.
    TempDir dir;
    SyntheticExr spec;
    const Id a = id_from_name("a");
    spec.pixel = [a](int, int) { return RankList{{a, 1.0f}}; };
    spec.with_metadata(manifest_of({"a"}));
    add_undecodable_type(spec);
    const std::string in = (dir / "two.exr").string();
    write_exr(in, spec);
    const std::string warning = "cryptomatte: warning: " + in +
                                ": CryptoMaterial: not loaded: unsupported hash 'md5' (only 'MurmurHash3_32' is defined)\n";

    const CommandResult key = cli({"key", in, "-l", "CryptoObject", "-s", "a", "-o", (dir / "k.exr").string()});
    ASSERT_EQ(key.exit_code, 0) << key.err;
    EXPECT_EQ(key.err, warning);
    EXPECT_DOUBLE_EQ(channel_sum(dir / "k.exr", "A"), 8 * 6);
    EXPECT_DOUBLE_EQ(channel_sum(dir / "k.exr", "CryptoMaterial00.G"), 0.25 * 8 * 6);  // carried through

    const CommandResult material = cli({"key", in, "-l", "CryptoMaterial", "-o", (dir / "m.exr").string()});
    EXPECT_EQ(material.exit_code, 1);
    EXPECT_NE(material.err.find("CryptoMaterial: unsupported hash 'md5' (only 'MurmurHash3_32' is defined)\n"),
              std::string::npos) << material.err;
    EXPECT_FALSE(fs::exists(dir / "m.exr"));

    ASSERT_EQ(cli({"extract", in, "-s", "a", "-o", (dir / "a.exr").string()}).exit_code, 1);  // two types
    ASSERT_EQ(cli({"extract", in, "-l", "CryptoObject", "-s", "a", "-o", (dir / "a.exr").string()}).exit_code, 0);
    const CommandResult into = cli({"encrypt", "--into", in, "--add", "b=" + (dir / "a.exr").string(),
                                    "-o", (dir / "e.exr").string()});
    ASSERT_EQ(into.exit_code, 0) << into.err;
    EXPECT_EQ(into.err, warning);
    EXPECT_DOUBLE_EQ(channel_sum(dir / "e.exr", "CryptoMaterial00.R"), 0.25 * 8 * 6);
}

TEST(CliOpenOptions, ABrokenManifestDegradesToAWarning) {
    // A manifest cut short: the type goes on without names, as in the gizmo, and says so.
    TempDir dir;
    SyntheticExr spec;
    const Id a = id_from_name("a");
    spec.pixel = [a](int x, int) { return x < 4 ? RankList{{a, 1.0f}} : RankList{}; };
    spec.with_metadata(R"({"a":")" + id_to_hex(a).substr(0, 4));
    const std::string in = (dir / "cut.exr").string();
    write_exr(in, spec);

    const CommandResult degraded = cli({"pick", in, "1", "1"});
    EXPECT_EQ(degraded.exit_code, 0);
    EXPECT_EQ(degraded.err.rfind("cryptomatte: warning: " + in + ": CryptoObject: manifest is not valid JSON at byte 10", 0), 0u)
        << degraded.err;
    EXPECT_TRUE(degraded.err.ends_with("; going on without names\n")) << degraded.err;
    EXPECT_NE(degraded.out.find("rank  0  " + id_to_hex(a) + "  "), std::string::npos) << degraded.out;
    const CommandResult lint = cli({"lint", in});
    EXPECT_EQ(lint.exit_code, 1) << lint.out;
    EXPECT_NE(lint.out.find("bad-manifest"), std::string::npos) << lint.out;
    // A pattern matches nothing, and says why.
    const CommandResult star = cli({"extract", in, "-s", "a*", "-o", (dir / "star.exr").string()});
    EXPECT_EQ(star.exit_code, 0);
    EXPECT_NE(star.err.find("CryptoObject: a* matches no name (the manifest could not be read)"), std::string::npos)
        << star.err;
    // The farm setting makes it an error, and writes nothing.
    const CommandResult strict = cli({"extract", in, "-s", "a", "--strict", "-o", (dir / "strict.exr").string()});
    EXPECT_EQ(strict.exit_code, 1);
    EXPECT_EQ(strict.err.rfind("cryptomatte: error: " + in + ": CryptoObject: manifest is not valid JSON at byte 10", 0), 0u)
        << strict.err;
    EXPECT_FALSE(fs::exists(dir / "strict.exr"));
    // info says it on stderr too, as a warning, and exits 0.
    const CommandResult info = cli({"info", in});
    EXPECT_EQ(info.exit_code, 0);
    EXPECT_EQ(info.err.rfind("cryptomatte: warning: " + in + ": CryptoObject: manifest is not valid JSON", 0), 0u)
        << info.err;
    // --no-manifest, which every reading command takes, ignores it on purpose: no warning.
    const CommandResult picked = cli({"pick", in, "1", "1", "--no-manifest"});
    EXPECT_EQ(picked.err, "");
    ASSERT_EQ(picked.exit_code, 0) << picked.err;
    EXPECT_NE(picked.out.find("rank  0  " + id_to_hex(a) + "  "), std::string::npos) << picked.out;
    EXPECT_NE(picked.out.find("1.000000  (not in the manifest)"), std::string::npos) << picked.out;

    // Names are hashed: "a" still selects its four columns.
    const CommandResult key = cli({"key", in, "-s", "a", "--no-manifest", "-o", (dir / "k.exr").string()});
    ASSERT_EQ(key.exit_code, 0) << key.err;
    EXPECT_DOUBLE_EQ(channel_sum(dir / "k.exr", "A"), 4 * 6);
    EXPECT_EQ(cli({"preview", in, "--no-manifest", "-o", (dir / "p.png").string()}).exit_code, 0);
    EXPECT_EQ(cli({"info", in, "--no-manifest"}).exit_code, 0);
    EXPECT_EQ(cli({"info", in}).exit_code, 0);
}

TEST(CliEncrypt, RoundTripThroughExtract) {
    TempDir dir;
    ASSERT_EQ(cli({"extract", kCornell, "-s", "sphere_*", "-o", (dir / "sphere.exr").string()}).exit_code, 0);
    const CommandResult encrypt = cli({"encrypt", "--add", "ball=" + (dir / "sphere.exr").string(), "--layer",
                                       "CryptoBall", "-o", (dir / "enc.exr").string()});
    ASSERT_EQ(encrypt.exit_code, 0) << encrypt.err;
    ASSERT_EQ(cli({"extract", (dir / "enc.exr").string(), "-s", "ball", "-o", (dir / "back.exr").string()}).exit_code, 0);
    OIIO::ImageBuf a((dir / "sphere.exr").string());
    OIIO::ImageBuf b((dir / "back.exr").string());
    const auto diff = OIIO::ImageBufAlgo::compare(a, b, 1e-6f, 1e-6f);
    EXPECT_EQ(diff.nfail, 0u);
    EXPECT_LE(diff.maxerror, 1e-6);
    const CommandResult lint = cli({"lint", (dir / "enc.exr").string()});
    EXPECT_EQ(lint.exit_code, 0) << lint.out;
    const CommandResult bad = cli({"encrypt", "--add", "nomatte", "-o", (dir / "x.exr").string()});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_EQ(bad.err, "cryptomatte: error: encrypt: --add 'nomatte': expected NAME=MATTE[:CHANNEL]; see "
                       "'cryptomatte encrypt --help'\n");
}

TEST(CliLint, ExitCodesAndFindings) {
    TempDir dir;
    SyntheticExr over;  // sums of 1.4 and an ID the manifest lacks
    over.pixel = [](int, int) { return RankList{{id_from_name("a"), 0.8f}, {id_from_name("zz"), 0.6f}}; };
    over.with_metadata("{\"a\":\"" + id_to_hex(id_from_name("a")) + "\"}");
    write_exr(dir / "warn.exr", over);
    SyntheticExr half = over;
    half.rank_type = Imf::HALF;
    write_exr(dir / "half.exr", half);

    const CommandResult warn = cli({"lint", (dir / "warn.exr").string(), "--json"});
    EXPECT_EQ(warn.exit_code, 3);
    const json j = json::parse(warn.out);
    std::vector<std::string> codes;
    for (const auto& f : j["files"][0]["findings"]) codes.push_back(f["code"]);
    EXPECT_EQ(codes, (std::vector<std::string>{"preview-layer", "unknown-ids", "coverage-above-one"}));
    EXPECT_EQ(j["summary"]["warnings"], 2);
    EXPECT_EQ(j["files"][0]["findings"][2]["message"], "48 pixels have coverage summing above 1 (up to 1.4000)");

    const CommandResult error = cli({"lint", (dir / "half.exr").string()});
    EXPECT_EQ(error.exit_code, 1);
    EXPECT_NE(error.out.find(": CryptoObject: error: rank channels are half float"), std::string::npos) << error.out;
    EXPECT_NE(error.out.find("[half-ranks]"), std::string::npos);

    EXPECT_EQ(cli({"lint", kCornell}).exit_code, 0);
}

TEST(CliSequence, BadFramesAreListedAndOthersStillWritten) {
    TempDir dir;
    write_sequence(dir, {1001, 1002, 1004});
    std::ofstream(dir / "shot.1003.exr") << "broken";
    const std::string pattern = (dir / "shot.####.exr").string();
    const CommandResult r = cli({"extract", pattern, "-s", "obj*", "-o", (dir / "m.####.exr").string()});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(fs::exists(dir / "m.1001.exr"));
    EXPECT_TRUE(fs::exists(dir / "m.1002.exr"));
    EXPECT_TRUE(fs::exists(dir / "m.1004.exr"));
    EXPECT_FALSE(fs::exists(dir / "m.1003.exr"));
    const std::string broken = (dir / "shot.1003.exr").string();
    EXPECT_EQ(r.err, "cryptomatte: error: " + broken + ": not an OpenEXR file\n" +
                         "cryptomatte: error: 1 of 4 frames failed:\n  frame 1003: " + broken +
                         ": not an OpenEXR file\n");
    EXPECT_EQ(r.err.find('\r'), std::string::npos);  // no progress bar off a terminal
    // Wildcards re-evaluated per frame: obj* is obj1001 on frame 1001, obj1004 on 1004.
    EXPECT_DOUBLE_EQ(channel_sum(dir / "m.1004.exr", "A"), 24.0);

    const CommandResult names = cli({"names", pattern, "obj*", "--frames", "1001-1002", "--json"});
    const json j = json::parse(names.out);
    EXPECT_EQ(j["files"][0]["frame"], 1001);
    EXPECT_EQ(j["files"][0]["names"][0]["name"], "obj1001");
    EXPECT_EQ(j["files"][1]["names"][0]["name"], "obj1002");

    const CommandResult fast = cli({"info", pattern, "--fail-fast", "--parallel-frames", "1"});
    EXPECT_EQ(fast.exit_code, 1);
    EXPECT_NE(fast.err.find("1 of 4 frames failed, 1 not run (fail-fast):"), std::string::npos) << fast.err;
}

TEST(CliSequence, LintSeesRankCountChanges) {
    TempDir dir;
    write_sequence(dir, {1, 2});
    write_sequence(dir, {3}, 4);
    const CommandResult r = cli({"lint", (dir / "shot.#.exr").string(), "--json"});
    EXPECT_EQ(r.exit_code, 3) << r.out;
    const json j = json::parse(r.out);
    ASSERT_EQ(j["sequence"].size(), 1u);
    EXPECT_EQ(j["sequence"][0]["code"], "rank-count-changes");
    EXPECT_EQ(j["sequence"][0]["message"], "6 ranks on frame 1 but 4 on frame 3");
}

TEST(CliSequence, MissingFramesAreSaidAndStrictRefusesThem) {
    TempDir dir;
    write_sequence(dir, {1001, 1002, 1005});
    const std::string pattern = (dir / "shot.####.exr").string();
    const CommandResult r = cli({"extract", pattern, "-s", "obj*", "-o", (dir / "m.####.exr").string()});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "cryptomatte: warning: " + pattern +
                         ": 2 frames missing in 1001-1005: 1003-1004; --frames chooses the frames\n");
    EXPECT_TRUE(fs::exists(dir / "m.1005.exr"));
    // The farm setting: refused before any work.
    const CommandResult strict =
        cli({"extract", pattern, "-s", "obj*", "-o", (dir / "s.####.exr").string(), "--strict"});
    EXPECT_EQ(strict.exit_code, 1);
    EXPECT_EQ(strict.err, "cryptomatte: error: " + pattern + ": 2 frames missing in 1001-1005: 1003-1004 (--strict)\n");
    EXPECT_FALSE(fs::exists(dir / "s.1001.exr"));
    // A sequence of every other frame has no gaps; --frames says which frames are wanted.
    TempDir odd;
    write_sequence(odd, {1001, 1003, 1005});
    const CommandResult every_other = cli({"info", (odd / "shot.####.exr").string()});
    EXPECT_EQ(every_other.err, "");
    const CommandResult chosen = cli({"info", pattern, "--frames", "1001-1002"});
    EXPECT_EQ(chosen.err, "");
}

TEST(CliSequence, AnOutputWithoutAFrameTokenIsAUsageError) {
    TempDir dir;
    write_sequence(dir, {1001, 1002});
    const std::string pattern = (dir / "shot.####.exr").string();
    const std::string output = (dir / "m.exr").string();
    const CommandResult r = cli({"extract", pattern, "-s", "obj*", "-o", output});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "cryptomatte: error: extract: " + output +
                         ": the output has no #### or %04d frame token, but there are 2 frames to write; see "
                         "'cryptomatte extract --help'\n");
    const CommandResult single =
        cli({"extract", (dir / "shot.1001.exr").string(), "-s", "obj*", "-o", (dir / "m.####.exr").string()});
    EXPECT_EQ(single.exit_code, 2);
    EXPECT_NE(single.err.find("the output has a frame token but the input is a single file"), std::string::npos);
}

TEST(CliPick, WithoutALayerEveryTypeIsPicked) {
    // As names lists every type: the pixel in each, in the file's order.
    const CommandResult text = cli({"pick", kMulti, "64", "40"});
    ASSERT_EQ(text.exit_code, 0) << text.err;
    const auto asset = text.out.find(kMulti + ": crypto_asset at (64, 40)\n");
    const auto material = text.out.find(kMulti + ": crypto_material at (64, 40)\n");
    const auto object = text.out.find(kMulti + ": crypto_object at (64, 40)\n");
    ASSERT_NE(object, std::string::npos) << text.out;
    EXPECT_LT(asset, material);
    EXPECT_LT(material, object);
    EXPECT_NE(text.out.find("0.894621  /obj/instance1:instances:263\n", object), std::string::npos) << text.out;
    const json j = json::parse(cli({"pick", kMulti, "64", "40", "--json"}).out)["files"][0];
    EXPECT_TRUE(j["layer"].is_null());
    ASSERT_EQ(j["types"].size(), 3u);
    EXPECT_EQ(j["types"][2]["layer"], "crypto_object");
    EXPECT_EQ(j["types"][2]["ranks"][0]["names"][0], "/obj/instance1:instances:263");
    // With -l, one type, as before.
    const json one = json::parse(cli({"pick", kMulti, "64", "40", "-l", "object", "--json"}).out)["files"][0];
    EXPECT_EQ(one["layer"], "crypto_object");
    EXPECT_FALSE(one.contains("types"));
}
