// The cryptomatte command: output, exit codes and exact error texts, on the bundled
// samples (samples/psyop) so it runs from a bare clone.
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

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

double image_sum(const fs::path& path) {
    OIIO::ImageBuf image(path.string());
    const auto stats = OIIO::ImageBufAlgo::computePixelStats(image);
    double sum = 0;
    for (std::size_t c = 0; c < stats.sum.size(); ++c) sum += stats.sum[c];
    return sum;
}

}  // namespace

TEST(Cli, UsageHelpVersion) {
    const CommandResult none = cli({});
    EXPECT_EQ(none.exit_code, 2);
    EXPECT_TRUE(none.out.empty());
    EXPECT_NE(none.err.find("Usage: cryptomatte"), std::string::npos) << none.err;

    const CommandResult help = cli({"--help"});
    EXPECT_EQ(help.exit_code, 0);
    EXPECT_NE(help.out.find("info"), std::string::npos);
    EXPECT_NE(help.out.find("extract"), std::string::npos);
    EXPECT_NE(help.out.find("Exit codes: 0 success, 1 failure, 2 usage error."), std::string::npos);

    const CommandResult version = cli({"--version"});
    EXPECT_EQ(version.exit_code, 0);
    EXPECT_EQ(version.out.rfind("cryptomatte 0.1.0 (OpenEXR 3.", 0), 0u) << version.out;

    const CommandResult unknown = cli({"frobnicate"});
    EXPECT_EQ(unknown.exit_code, 2);
    EXPECT_NE(unknown.err.find("cryptomatte: error: "), std::string::npos);

    const CommandResult no_select = cli({"extract", kSpecial, "-o", "x.exr"});
    EXPECT_EQ(no_select.exit_code, 2);
    EXPECT_EQ(no_select.err, "cryptomatte: error: extract: give a selection with --select, or --all for every "
                             "name; see 'cryptomatte extract --help'\n");
}

TEST(Cli, InfoText) {
    const CommandResult r = cli({"info", kSpecial});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    EXPECT_EQ(r.out.rfind(kSpecial + ": 1 part, 1 Cryptomatte type\n", 0), 0u) << r.out;
    for (const char* line : {
             "  type special_chars (key fbb35e3)\n",
             "    hash: MurmurHash3_32, conversion: uint32_to_float32\n",
             "    ranks: 6 in layers special_chars00, special_chars01, special_chars02\n",
             "    compression: zips\n",
             "    data window: (0, 0) - (63, 63), 64x64\n",
             "    manifest: embedded, 4 names\n",
             "    collisions: none\n",
         })
        EXPECT_NE(r.out.find(line), std::string::npos) << line << "\nin:\n" << r.out;
}

TEST(Cli, InfoJsonForEveryType) {
    const CommandResult r = cli({"info", "--json", kMulti, kCornell, kSidecar});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto json = nlohmann::json::parse(r.out);
    ASSERT_EQ(json["files"].size(), 3u);
    const auto& multi = json["files"][0];
    EXPECT_EQ(multi["file"], kMulti);
    ASSERT_EQ(multi["types"].size(), 3u);
    EXPECT_EQ(multi["types"][2]["name"], "crypto_object");
    EXPECT_EQ(multi["types"][2]["manifest"]["names"], 407);
    EXPECT_EQ(multi["types"][2]["rank_count"], 6);
    EXPECT_EQ(multi["types"][2]["ranks"][5]["coverage"], "crypto_object02.A");
    EXPECT_EQ(multi["types"][2]["preview_channels"].size(), 3u);
    EXPECT_TRUE(multi["types"][2]["problem"].is_null());
    const auto& cornell = json["files"][1]["types"][0];
    EXPECT_EQ(cornell["name"], "uCryptoWildcard");
    EXPECT_EQ(cornell["key"], "2ae4678");
    EXPECT_EQ(cornell["data_window"], nlohmann::json({167, 0, 792, 539}));
    EXPECT_EQ(cornell["display_window"], nlohmann::json({0, 0, 959, 539}));
    const auto& sidecar = json["files"][2]["types"][0]["manifest"];
    EXPECT_EQ(sidecar["source"], "sidecar");
    EXPECT_EQ(sidecar["names"], 8);
    EXPECT_EQ(fs::path(sidecar["path"].get<std::string>()).filename(),
              "sidecar_manifest.crypto_asset.json");
}

TEST(Cli, InfoGoesOnAfterABadFile) {
    const CommandResult r = cli({"info", "nope.exr", kSpecial});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.err, "cryptomatte: error: nope.exr: no such file\n");
    EXPECT_NE(r.out.find("type special_chars"), std::string::npos);
}

TEST(Cli, MissingOutputFoldersAreMade) {
    // As the README's own example: a fresh clone has no out/.
    TempDir dir;
    const fs::path out = dir / "out/instances/one.exr";
    const CommandResult r = cli({"extract", kMulti, "--layer", "crypto_object", "--select",
                                 "/obj/instance1:instances:1*, -/obj/instance1:instances:10", "-o", out.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::is_regular_file(out));
    // {name} files too, each in the folder its pattern names.
    const CommandResult names = cli({"extract", kSpecial, "--all", "-o", (dir / "mattes/{name}/m.exr").string()});
    ASSERT_EQ(names.exit_code, 0) << names.err;
    std::size_t made = 0;
    for (const auto& entry : fs::directory_iterator(dir / "mattes")) made += fs::is_regular_file(entry.path() / "m.exr");
    EXPECT_GT(made, 1u);
}

TEST(Cli, ExtractErrors) {
    TempDir dir;
    const std::string out = (dir / "m.exr").string();
    std::ofstream(dir / "text.exr") << "hello";
    write_exr(dir / "plain.exr", SyntheticExr{});

    const std::pair<std::vector<std::string>, std::string> cases[] = {
        {{"extract", "missing.exr", "-s", "a", "-o", out},
         "cryptomatte: error: missing.exr: no such file\n"},
        {{"extract", (dir / "text.exr").string(), "-s", "a", "-o", out},
         "cryptomatte: error: " + (dir / "text.exr").string() + ": not an OpenEXR file\n"},
        {{"extract", (dir / "plain.exr").string(), "-s", "a", "-o", out},
         "cryptomatte: error: " + (dir / "plain.exr").string() +
             ": no Cryptomatte metadata (cryptomatte/<key>/name) in any part, but rank channels of CryptoObject are "
             "there (CryptoObject00.R, ...): --no-manifest decodes them, the spec's hash assumed and names hashed\n"},
        {{"extract", kMulti, "-s", "a", "-o", out},
         "cryptomatte: error: " + kMulti +
             ": the file holds 3 Cryptomatte types; choose one of: crypto_asset, crypto_material, "
             "crypto_object (with -l)\n"},
        {{"extract", kMulti, "--layer", "crypto_thing", "-s", "a", "-o", out},
         "cryptomatte: error: " + kMulti +
             ": crypto_thing: no such Cryptomatte type; available: crypto_asset, crypto_material, "
             "crypto_object (with -l)\n"},
        {{"extract", kSpecial, "-s", "\"unclosed", "-o", out},
         "cryptomatte: error: " + kSpecial +
             ": special_chars: matte list: unterminated quote at column 1\n"},
        {{"extract", kSpecial, "-s", "*", "-o", kSpecial},
         "cryptomatte: error: " + kSpecial +
             ": the output would overwrite the input; choose another path\n"},
        // A file where the output's folder would be made.
        {{"extract", kSpecial, "-s", "*", "-o", (dir / "text.exr/sub/m.exr").string()},
         "cryptomatte: error: " + (dir / "text.exr/sub/m.exr").string() + ": cannot make the output folder " +
             (dir / "text.exr/sub").string() + ": Not a directory\n"},
    };
    const std::string special_before = file_bytes(kSpecial);
    for (const auto& [args, expected] : cases) {
        const CommandResult r = cli(args);
        EXPECT_EQ(r.exit_code, 1) << args[1];
        EXPECT_EQ(r.err, expected);
        EXPECT_TRUE(r.out.empty());
    }
    // Nothing was written, not even a temporary, and the input is untouched.
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 2);
    EXPECT_EQ(file_bytes(kSpecial), special_before);
}

TEST(Cli, ExtractExrAndPng) {
    TempDir dir;
    const CommandResult exr = cli({"extract", kCornell, "--select", "*Rect*", "-o",
                                   (dir / "rect.exr").string()});
    ASSERT_EQ(exr.exit_code, 0) << exr.err;
    EXPECT_TRUE(exr.out.empty());
    EXPECT_NEAR(image_sum(dir / "rect.exr"), 60322.0764 + 51411.4461, 2e-2);
    OIIO::ImageBuf matte((dir / "rect.exr").string());
    EXPECT_EQ(matte.spec().nchannels, 1);
    EXPECT_EQ(matte.spec().channelnames[0], "A");
    EXPECT_EQ(matte.spec().format, OIIO::TypeDesc::FLOAT);
    EXPECT_EQ(matte.spec().full_width, 960);
    EXPECT_EQ(matte.spec().get_string_attribute("cryptomatteMatte/selection"), "*Rect*");
    EXPECT_EQ(matte.spec().get_string_attribute("cryptomatteMatte/layer"), "uCryptoWildcard");

    const CommandResult png = cli({"extract", kCornell, "--layer", "uCryptoWildcard", "--select",
                                   R"("has_\*_asterisk")", "-o", (dir / "a.png").string()});
    ASSERT_EQ(png.exit_code, 0) << png.err;
    OIIO::ImageBuf image((dir / "a.png").string());
    EXPECT_EQ(image.spec().width, 960);
    EXPECT_EQ(image.spec().format, OIIO::TypeDesc::UINT16);
    float value = 0;
    image.getpixel(600, 389, &value, 1);
    EXPECT_FLOAT_EQ(value, 1.0f);
    image.getpixel(100, 389, &value, 1);  // outside the data window
    EXPECT_FLOAT_EQ(value, 0.0f);
}

TEST(Cli, ExtractOutputCompression) {
    TempDir dir;
    // --all goes through write_exr_channels, one matte through write_image: both honour it.
    for (const char* mode : {"--all", "--select=*Rect*"}) {
        SCOPED_TRACE(mode);
        // Fresh names per mode: OpenImageIO's image cache may keep a rewritten file's old pixels.
        const std::string tag = mode[2] == 'a' ? "all" : "rect";
        const fs::path zip = dir / ("zip_" + tag + ".exr"), rle = dir / ("rle_" + tag + ".exr");
        ASSERT_EQ(cli({"extract", kCornell, mode, "-o", zip.string()}).exit_code, 0);
        const CommandResult r = cli({"extract", kCornell, mode, "--compression", "rle", "-o", rle.string()});
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_EQ(OIIO::ImageBuf(zip.string()).spec().get_string_attribute("compression"), "zip");
        EXPECT_EQ(OIIO::ImageBuf(rle.string()).spec().get_string_attribute("compression"), "rle");
        EXPECT_DOUBLE_EQ(image_sum(rle), image_sum(zip));
    }
    const CommandResult lossy = cli({"extract", kCornell, "--all", "--compression", "dwaa", "-o",
                                     (dir / "x.exr").string()});
    EXPECT_EQ(lossy.exit_code, 2);
    EXPECT_NE(lossy.err.find("--compression: dwaa not in {none,rle,zips,zip,piz}"), std::string::npos) << lossy.err;
    EXPECT_FALSE(fs::exists(dir / "x.exr"));
}

TEST(Cli, ExtractBySidecarAndRawId) {
    TempDir dir;
    const CommandResult named = cli({"extract", kSidecar, "-s", "default", "-o",
                                     (dir / "named.exr").string()});
    ASSERT_EQ(named.exit_code, 0) << named.err;
    // The same matte selected by its raw float ID.
    const std::string raw = format_float_id(0x42c9679fu);
    const CommandResult by_id = cli({"extract", kSidecar, "-s", raw, "-o", (dir / "id.exr").string()});
    ASSERT_EQ(by_id.exit_code, 0) << by_id.err;
    EXPECT_GT(image_sum(dir / "named.exr"), 100.0);
    EXPECT_DOUBLE_EQ(image_sum(dir / "named.exr"), image_sum(dir / "id.exr"));
}

TEST(Cli, ExtractWarnsAboutUnknownNamesButSucceeds) {
    TempDir dir;
    const CommandResult r = cli({"extract", kSpecial, "-s", "nosuch, nope*", "-o",
                                 (dir / "m.exr").string()});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.err, "cryptomatte: warning: " + kSpecial +
                         ": special_chars: nosuch is not in the manifest; selecting its hash " +
                         format_float_id(id_from_name("nosuch")) + "\n" +
                         "cryptomatte: warning: " + kSpecial +
                         ": special_chars: nope* matches no name in the manifest\n" +
                         "cryptomatte: warning: " + kSpecial +
                         ": special_chars: no pixel holds any selected ID; the matte is 0 everywhere\n");
    EXPECT_DOUBLE_EQ(image_sum(dir / "m.exr"), 0.0);
}

TEST(Cli, RanksWithoutIdsAreSaidByLintAndExtract) {
    // As the V-Ray render in Synthesis AI's repository: a manifest of names, every rank 0.
    TempDir dir;
    SyntheticExr spec;
    spec.with_metadata(R"({"cube":")" + id_to_hex(id_from_name("cube")) + R"(","/cube1":")" +
                       id_to_hex(id_from_name("/cube1")) + R"("})");
    write_exr(dir / "empty.exr", spec);
    const std::string file = (dir / "empty.exr").string();
    const CommandResult lint = cli({"lint", file});
    EXPECT_EQ(lint.exit_code, 3);
    EXPECT_NE(lint.out.find(file + ": CryptoObject: warning: no pixel holds an ID: every rank is 0, so the "
                                   "manifest's 2 names select nothing [no-ids-in-pixels]\n"),
              std::string::npos)
        << lint.out;
    const CommandResult extract = cli({"extract", file, "-s", "cube", "-o", (dir / "m.exr").string()});
    EXPECT_EQ(extract.exit_code, 0);
    EXPECT_EQ(extract.err, "cryptomatte: warning: " + file +
                               ": CryptoObject: no pixel holds any selected ID; the matte is 0 everywhere\n");
    // The farm setting: an error, and nothing written.
    const CommandResult strict =
        cli({"extract", file, "-s", "cube", "-o", (dir / "s.exr").string(), "--strict"});
    EXPECT_EQ(strict.exit_code, 1);
    EXPECT_EQ(strict.err, "cryptomatte: error: " + file +
                              ": CryptoObject: no pixel holds any selected ID; the matte is 0 everywhere\n");
    EXPECT_FALSE(fs::exists(dir / "s.exr"));
}

// docs/cli.md is the reference: every command and every long option that --help shows
// must be documented there.
TEST(Cli, HelpAndDocsAgree) {
    std::ifstream in(fs::path(CRYPTOMATTE_SOURCE_DIR) / "docs/cli.md");
    const std::string docs((std::istreambuf_iterator<char>(in)), {});
    for (const char* command :
         {"info", "names", "pick", "extract", "decrypt", "preview", "lint", "key", "encrypt", "prune", "repack", "merge",
          "dataset"}) {
        EXPECT_NE(docs.find(std::string("## `cryptomatte ") + command), std::string::npos) << command;
        const CommandResult help = cli({command, "--help"});
        ASSERT_EQ(help.exit_code, 0) << command;
        for (std::size_t at = help.out.find("--"); at != std::string::npos; at = help.out.find("--", at + 2)) {
            std::size_t end = at + 2;
            while (end < help.out.size() && (std::isalnum(static_cast<unsigned char>(help.out[end])) || help.out[end] == '-'))
                ++end;
            const std::string option = help.out.substr(at, end - at);
            if (option == "--" || option == "--help") continue;
            EXPECT_NE(docs.find(option), std::string::npos) << command << " " << option << " is not in docs/cli.md";
        }
    }
}

TEST(Cli, AnOptionTypoSuggestsTheOption) {
    const CommandResult r = cli({"extract", kSpecial, "--selct", "x", "-o", "m.exr"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "cryptomatte: error: extract: The following arguments were not expected: x --selct; did you "
                     "mean --select or --split?; see 'cryptomatte extract --help'\n");
    const CommandResult value = cli({"names", kSpecial, "--jsn"});
    EXPECT_EQ(value.err, "cryptomatte: error: names: The following argument was not expected: --jsn; did you mean "
                         "--json?; see 'cryptomatte names --help'\n");
    // Nothing near: CLI11's words alone.
    const CommandResult far = cli({"info", kSpecial, "--zzzzzz"});
    EXPECT_EQ(far.err, "cryptomatte: error: info: The following argument was not expected: --zzzzzz; see "
                       "'cryptomatte info --help'\n");
}

TEST(Cli, StrippedMetadataWithRankChannelsSaysHowToDecodeThem) {
    // A compositing step dropped the header's metadata, kept CryptoObject00.R ... : say what is there.
    TempDir dir;
    SyntheticExr spec;  // no metadata
    spec.pixel = [](int x, int) -> RankList { return x < 4 ? RankList{{id_from_name("a"), 1.0f}} : RankList{}; };
    write_exr(dir / "stripped.exr", spec);
    const std::string file = (dir / "stripped.exr").string();
    const CommandResult refused = cli({"extract", file, "-s", "a", "-o", (dir / "m.exr").string()});
    EXPECT_EQ(refused.exit_code, 1);
    EXPECT_EQ(refused.err, "cryptomatte: error: " + file +
                               ": no Cryptomatte metadata (cryptomatte/<key>/name) in any part, but rank channels "
                               "of CryptoObject are there (CryptoObject00.R, ...): --no-manifest decodes them, the "
                               "spec's hash assumed and names hashed\n");
    // As it says: decoded, names hashed, with a warning.
    const CommandResult decoded =
        cli({"extract", file, "-s", "a", "-o", (dir / "m.exr").string(), "--no-manifest"});
    EXPECT_EQ(decoded.exit_code, 0) << decoded.err;
    EXPECT_EQ(decoded.err, "cryptomatte: warning: " + file +
                               ": CryptoObject: no Cryptomatte metadata: decoded from its rank channels, assuming "
                               "the spec's MurmurHash3_32 IDs\n");
    EXPECT_DOUBLE_EQ(image_sum(dir / "m.exr"), 4.0 * 6.0);  // 4 columns of 6 rows
}

TEST(Cli, HalfRanksWhoseIdsOverflowedAreRefusedPlainly) {
    // As Karma's 16-bit file: IDs rounded to half floats are infinite or 0.
    TempDir dir;
    SyntheticExr spec;
    spec.rank_type = Imf::HALF;
    spec.pixel = [](int x, int) -> RankList { return x < 4 ? RankList{{id_from_name("/cube1"), 1.0f}} : RankList{}; };
    spec.with_metadata(R"({"/cube1":")" + id_to_hex(id_from_name("/cube1")) + R"("})");
    write_exr(dir / "half.exr", spec);
    const std::string file = (dir / "half.exr").string();
    const CommandResult refused = cli({"extract", file, "-s", "/cube1", "-o", (dir / "m.exr").string()});
    EXPECT_EQ(refused.exit_code, 1);
    EXPECT_EQ(refused.err, "cryptomatte: error: " + file +
                               ": CryptoObject: rank channels are half float, so IDs cannot be matched exactly; "
                               "allow half ranks explicitly to decode them anyway (--allow-half)\n");
    const CommandResult lost =
        cli({"extract", file, "-s", "/cube1", "-o", (dir / "m.exr").string(), "--allow-half"});
    EXPECT_EQ(lost.exit_code, 1);
    EXPECT_NE(lost.err.find(file + ": CryptoObject: the IDs overflowed in half floats and cannot be recovered; "
                                   "re-render with 32-bit ranks\n"),
              std::string::npos)
        << lost.err;
    EXPECT_FALSE(fs::exists(dir / "m.exr"));
}

TEST(Cli, LintGradesBlendersSumsAboveOneAsInfo) {
    TempDir dir;
    SyntheticExr spec;
    spec.pixel = [](int, int) -> RankList { return {{id_from_name("a"), 0.8f}, {id_from_name("b"), 0.32f}}; };
    spec.with_metadata(manifest_of({"a", "b"}));
    write_exr(dir / "other.exr", spec);
    spec.attributes.emplace_back("BlenderMultiChannel", "Blender V2.55.1 and newer");
    write_exr(dir / "blender.exr", spec);
    const std::string blender = (dir / "blender.exr").string(), other = (dir / "other.exr").string();
    const CommandResult b = cli({"lint", blender});
    EXPECT_EQ(b.exit_code, 0) << b.out;
    EXPECT_NE(b.out.find(blender + ": CryptoObject: info: 48 pixels have coverage summing above 1 (up to 1.1200); "
                                   "expected from Blender, whose Cycles writes sums above 1 behind transparency "
                                   "[coverage-above-one]\n"),
              std::string::npos)
        << b.out;
    // Anyone else's, or Blender's under --strict: a warning.
    EXPECT_EQ(cli({"lint", other}).exit_code, 3);
    const CommandResult strict = cli({"lint", blender, "--strict"});
    EXPECT_EQ(strict.exit_code, 1);
    EXPECT_NE(strict.out.find("warning: 48 pixels have coverage summing above 1 (up to 1.1200) [coverage-above-one]"),
              std::string::npos)
        << strict.out;
}

TEST(Cli, APngOrTiffThatCannotBeWrittenGivesTheSystemsReason) {
    // procfs takes no new files, even from root: the system's reason, not only "could not open".
    for (const char* out : {"/proc/cryptomatte_test.png", "/proc/cryptomatte_test.tif"}) {
        const CommandResult r = cli({"extract", kSpecial, "-s", "*", "-o", out});
        EXPECT_EQ(r.exit_code, 1);
        EXPECT_EQ(r.err, fmt::format("cryptomatte: error: {}: cannot write: No such file or directory\n", out));
    }
}
