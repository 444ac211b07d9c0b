// Issue 14, "no silent wrong result": every command does what was asked, or says why and
// exits non-zero. Exact exit codes and exact message texts.
#include "support/fixtures.h"
#include "support/run_command.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/id.h>

#include <OpenImageIO/imagebuf.h>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

std::size_t file_count(const fs::path& dir) {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

std::string see(const std::string& command) { return "; see 'cryptomatte " + command + " --help'\n"; }

}  // namespace

TEST(CliOutputs, EveryImageWriterPicksTheFormatFromTheExtension) {
    TempDir dir;
    const std::string png = (dir / "keyed.png").string();
    // key keeps the Cryptomatte channels: only an EXR holds them.
    const CommandResult key = cli({"key", kSpecial, "-o", png});
    EXPECT_EQ(key.exit_code, 1);
    EXPECT_EQ(key.err, "cryptomatte: error: " + png + ": key writes Cryptomatte ranks and manifests; only .exr holds them\n");
    EXPECT_FALSE(fs::exists(png));

    // Without them, the PNG is a real PNG, not an EXR under another name.
    const CommandResult removed = cli({"key", kSpecial, "--remove-channels", "-o", png});
    ASSERT_EQ(removed.exit_code, 0) << removed.err;
    std::ifstream in(png, std::ios::binary);
    char magic[4] = {};
    in.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG");
    EXPECT_EQ(OIIO::ImageBuf(png).spec().nchannels, 4);

    const std::string tif = (dir / "preview.tif").string();
    const CommandResult preview = cli({"preview", kSpecial, "-o", tif});
    ASSERT_EQ(preview.exit_code, 0) << preview.err;
    EXPECT_EQ(OIIO::ImageBuf(tif).spec().nchannels, 3);
    EXPECT_EQ(std::string(OIIO::ImageBuf(tif).file_format_name()), "tiff");
}

TEST(CliOutputs, OutputsAFormatCannotHoldAreRefusedBeforeAnyWork) {
    TempDir dir;
    const std::string foo = (dir / "x.foo").string();
    const std::string bare = (dir / "x").string();
    const std::string png = (dir / "x.png").string();
    const std::pair<std::vector<std::string>, std::string> usage[] = {
        {{"extract", kSpecial, "-s", "*", "-o", foo},
         "cryptomatte: error: extract: " + foo + ": unknown output extension .foo (use .exr, .png, .tif)" + see("extract")},
        {{"extract", kSpecial, "-s", "*", "-o", bare},
         "cryptomatte: error: extract: " + bare + ": no output extension (use .exr, .png, .tif)" + see("extract")},
        {{"decrypt", kSpecial, "--all", "-o", foo},
         "cryptomatte: error: decrypt: " + foo + ": unknown output extension .foo (use .exr, .png, .tif)" + see("decrypt")},
        {{"key", kSpecial, "-o", foo},
         "cryptomatte: error: key: " + foo + ": unknown output extension .foo (use .exr, .png, .tif)" + see("key")},
        {{"preview", kSpecial, "-o", foo},
         "cryptomatte: error: preview: " + foo + ": unknown output extension .foo (use .exr, .png, .tif)" + see("preview")},
        {{"encrypt", "--add", "a=missing.png", "-o", png},
         "cryptomatte: error: encrypt: " + png + ": encrypt writes Cryptomatte ranks and manifests; only .exr holds them" +
             see("encrypt")},
    };
    for (const auto& [args, expected] : usage) {
        const CommandResult r = cli(args);
        EXPECT_EQ(r.exit_code, 2) << args[0];
        EXPECT_EQ(r.err, expected);
    }
    // Known only once the manifest is read, still before any pixel.
    const CommandResult many = cli({"extract", kMulti, "-l", "crypto_object", "--all", "-o", png});
    EXPECT_EQ(many.exit_code, 1);
    EXPECT_EQ(many.err, "cryptomatte: error: " + png + ": extract writes 407 channels; only .exr and .tif hold them\n");
    // Nothing written, and no temporary name in any message.
    EXPECT_EQ(file_count(dir.path()), 0u);
}

TEST(CliOutputs, SplitWithNothingSelectedSaysSo) {
    TempDir dir;
    const std::string out = (dir / "s.exr").string();
    const CommandResult r = cli({"extract", kSpecial, "--split", "-s", "nope*", "-o", out});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.err, "cryptomatte: warning: " + kSpecial + ": special_chars: nope* matches no name in the manifest\n" +
                         "cryptomatte: error: " + kSpecial + ": special_chars: nothing selected\n");
    EXPECT_EQ(file_count(dir.path()), 0u);
}

TEST(CliUsage, ContradictionsAndBadValuesAreUsageErrors) {
    TempDir dir;
    const std::string out = (dir / "x.exr").string();
    const std::pair<std::vector<std::string>, std::string> cases[] = {
        {{"extract", kSpecial, "--all", "-s", "a", "-o", out},
         "cryptomatte: error: extract: --select and --all cannot be used together" + see("extract")},
        {{"preview", kSpecial, "--mode", "edge", "-o", out},
         "cryptomatte: error: preview: --mode: 'edge' is not one of: colors, edges" + see("preview")},
        {{"key", kSpecial, "--preview", "sepia", "-o", out},
         "cryptomatte: error: key: --preview: 'sepia' is not one of: colors, edges, none" + see("key")},
        {{"encrypt", "--ranks", "abc", "--add", "a=b.png", "-o", out},
         "cryptomatte: error: encrypt: --ranks: 'abc' is not an integer" + see("encrypt")},
        {{"extract", kSpecial, "-s", "a", "--frames", "1005-1001", "-o", out},
         "cryptomatte: error: extract: --frames: frame range: the range ends before it starts in \"1005-1001\" at "
         "column 1" + see("extract")},
        {{"extract", kSpecial, "-s", "a", "-o", out, "-o", out},
         "cryptomatte: error: extract: --output may be given only once" + see("extract")},
        {{"extract", kSpecial, "-s", "a"}, "cryptomatte: error: extract: --output is required" + see("extract")},
        {{"names", kSpecial, "--count", "--quoted"},
         "cryptomatte: error: names: --count and --quoted cannot be used together" + see("names")},
        {{"extract", kSpecial, "-o", out},
         "cryptomatte: error: extract: give a selection with --select, or --all for every name" + see("extract")},
        {{"frobnicate"}, "cryptomatte: error: unknown command 'frobnicate'; see 'cryptomatte --help'\n"},
        {{"extract", kSpecial, "-s", "a", "--layout", "parts", "-o", out},
         "cryptomatte: error: extract: --layout parts: one matte is one image; use it with --all or --split" +
             see("extract")},
        {{"extract", kSpecial, "--all", "--layout", "parts", "-o", (dir / "{name}.exr").string()},
         "cryptomatte: error: extract: --layout parts writes one file; a {name} output writes one per name" +
             see("extract")},
        {{"decrypt", kSpecial, "--all", "--layout", "parts", "-o", (dir / "x.tif").string()},
         "cryptomatte: error: decrypt: --layout parts: parts are EXR only; use .exr" + see("decrypt")},
        {{"extract", kSpecial, "-s", "a", "--half", "-o", (dir / "x.png").string()},
         "cryptomatte: error: extract: --half: half floats are EXR only; use .exr" + see("extract")},
        {{"extract", kSpecial, "--all", "--layout", "tiles", "-o", out},
         "cryptomatte: error: extract: --layout: tiles not in {channels,parts}" + see("extract")},
    };
    for (const auto& [args, expected] : cases) {
        const CommandResult r = cli(args);
        EXPECT_EQ(r.exit_code, 2) << args[0];
        EXPECT_EQ(r.err, expected);
        EXPECT_TRUE(r.out.empty());
    }
    EXPECT_EQ(file_count(dir.path()), 0u);
}

TEST(CliUsage, EveryHelpFooterListsItsOwnExitCodes) {
    for (const char* command : {"info", "pick", "extract", "decrypt", "preview", "key", "encrypt"}) {
        const CommandResult help = cli({command, "--help"});
        EXPECT_EQ(help.exit_code, 0);
        EXPECT_NE(help.out.find("Exit codes: 0 success, 1 failure, 2 usage error.\n"), std::string::npos) << command;
    }
    EXPECT_NE(cli({"lint", "--help"}).out.find("Exit codes: 0 clean (infos only), 3 warnings only, 1 errors, 2 usage error.\n"),
              std::string::npos);
    EXPECT_NE(cli({"names", "--help"}).out.find(
                  "Exit codes: 0 success, 1 failure or a pattern that matches nothing, 2 usage error.\n"),
              std::string::npos);
}

TEST(CliStrict, AnyWarningIsAnErrorAndNothingIsWritten) {
    TempDir dir;
    const std::string out = (dir / "m.exr").string();
    const std::string warning = kSpecial + ": special_chars: sphere* matches no name in the manifest\n";
    // The gizmo's behaviour stays the default: a warning, an all-zero matte, exit 0.
    const CommandResult lenient = cli({"extract", kSpecial, "-s", "sphere*", "-o", out});
    EXPECT_EQ(lenient.exit_code, 0);
    EXPECT_EQ(lenient.err, "cryptomatte: warning: " + warning);
    EXPECT_TRUE(fs::exists(out));
    fs::remove(out);

    for (const char* command : {"extract", "key", "preview"}) {
        SCOPED_TRACE(command);
        const CommandResult strict = cli({command, kSpecial, "-s", "sphere*", "--strict", "-o", out});
        EXPECT_EQ(strict.exit_code, 1);
        EXPECT_EQ(strict.err, "cryptomatte: error: " + warning);
        EXPECT_EQ(file_count(dir.path()), 0u);
    }
    const CommandResult names = cli({"names", kSpecial, "sphere*", "--strict"});
    EXPECT_EQ(names.exit_code, 1);
    EXPECT_EQ(names.err, "cryptomatte: error: " + warning);
}

TEST(CliStrict, PreviewAndKeyWarnWithTheTypeNamed) {
    TempDir dir;
    for (const char* command : {"key", "preview"}) {
        const CommandResult r = cli({command, kSpecial, "-s", "box*", "-o", (dir / "o.exr").string()});
        EXPECT_EQ(r.exit_code, 0) << command;
        EXPECT_EQ(r.err, "cryptomatte: warning: " + kSpecial + ": special_chars: box* matches no name in the manifest\n");
    }
}

TEST(CliStrict, ABatchListsTheFramesWhereAnEntryMatchedNothing) {
    TempDir dir;
    fs::copy_file(kSpecial, dir / "shot.1001.exr");
    fs::copy_file(kSpecial, dir / "shot.1002.exr");
    const std::string pattern = (dir / "shot.####.exr").string();
    const CommandResult r = cli({"extract", pattern, "-s", "nope*", "-j", "1", "-o", (dir / "m.####.exr").string()});
    EXPECT_EQ(r.exit_code, 0);
    const std::string f1 = (dir / "shot.1001.exr").string(), f2 = (dir / "shot.1002.exr").string();
    EXPECT_EQ(r.err, "cryptomatte: warning: " + f1 + ": special_chars: nope* matches no name in the manifest\n"
                     "cryptomatte: warning: " + f2 + ": special_chars: nope* matches no name in the manifest\n"
                     "cryptomatte: warning: 2 of 2 frames: a selection entry matched nothing:\n"
                     "  frame 1001: " + f1 + "\n"
                     "  frame 1002: " + f2 + "\n");
    EXPECT_TRUE(fs::exists(dir / "m.1001.exr"));
    EXPECT_TRUE(fs::exists(dir / "m.1002.exr"));
}

TEST(CliNames, APatternThatMatchesNothingWarnsAndExitsOne) {
    const CommandResult none = cli({"names", kSpecial, "box*"});
    EXPECT_EQ(none.exit_code, 1);
    EXPECT_TRUE(none.out.empty());
    EXPECT_EQ(none.err, "cryptomatte: warning: " + kSpecial + ": special_chars: box* matches no name in the manifest\n");
    // One pattern matching is not enough, as with grep -e.
    const CommandResult some = cli({"names", kSpecial, "равнина", "box*"});
    EXPECT_EQ(some.exit_code, 1);
    EXPECT_EQ(some.out, "9623511e  равнина\n");
    const CommandResult all = cli({"names", kSpecial, "равнина"});
    EXPECT_EQ(all.exit_code, 0);
    EXPECT_TRUE(all.err.empty());
}

TEST(CliNames, QuotedPrintsEntriesThatSelectExactlyThatName) {
    const CommandResult r = cli({"names", kCornell, "--quoted", "has*"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "\"has_\\*_asterisk\"\nhas_n_asterisk\n");
    // Pasted back, the first selects only itself (not has_n_asterisk).
    const CommandResult back = cli({"names", kCornell, "\"has_\\*_asterisk\""});
    EXPECT_EQ(back.exit_code, 0) << back.err;
    EXPECT_EQ(back.out, "5def0d04  has_*_asterisk\n");
}

TEST(CliNames, NukeNodeIsAGizmoKeyingTheNamesThatMatch) {
    const CommandResult r = cli({"names", kCornell, "sphere*", "has_\\*_asterisk", "--nuke-node"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "set cut_paste_input [stack 0]\n"
                     "push $cut_paste_input\n"
                     "Cryptomatte {\n"
                     " cryptoLayer \"uCryptoWildcard\"\n"
                     " cryptoLayerLock true\n"
                     " matteList \"\\\"has_\\\\*_asterisk\\\", \\\"sphere_\\\\?_2\\\"\"\n"
                     " selected true\n"
                     "}\n");
    EXPECT_TRUE(r.err.empty()) << r.err;
    // One type keyed: a file of several needs -l, and says which.
    const CommandResult several = cli({"names", kMulti, "--nuke-node"});
    EXPECT_EQ(several.exit_code, 1);
    EXPECT_EQ(several.err, "cryptomatte: error: " + kMulti +
                               ": the file holds 3 Cryptomatte types; choose one of: crypto_asset, crypto_material, "
                               "crypto_object (with -l)\n");
    const CommandResult asset = cli({"names", kMulti, "-l", "crypto_asset", "--nuke-node"});
    ASSERT_EQ(asset.exit_code, 0) << asset.err;
    EXPECT_NE(asset.out.find(" cryptoLayer \"crypto_asset\"\n"), std::string::npos) << asset.out;
    EXPECT_NE(asset.out.find(" matteList \"ball_asset, toroidal_asset\"\n"), std::string::npos) << asset.out;
    // Nothing matched: no node, and exit 1 as names always does.
    const CommandResult nothing = cli({"names", kCornell, "nothing*", "--nuke-node"});
    EXPECT_EQ(nothing.exit_code, 1);
    EXPECT_TRUE(nothing.out.empty()) << nothing.out;
    // A sequence: one list keys every frame, so the names of one frame are not offered as it.
    TempDir dir;
    for (const char* frame : {"shot.0001.exr", "shot.0002.exr"}) fs::copy_file(kCornell, dir / frame);
    const CommandResult sequence = cli({"names", (dir / "shot.####.exr").string(), "--nuke-node"});
    EXPECT_EQ(sequence.exit_code, 2);
    EXPECT_EQ(sequence.err, "cryptomatte: error: names: --nuke-node lists the names of one file, not of a sequence" + see("names"));
    const CommandResult with_json = cli({"names", kCornell, "--nuke-node", "--json"});
    EXPECT_EQ(with_json.exit_code, 2);
    EXPECT_EQ(with_json.err, "cryptomatte: error: names: --json and --nuke-node cannot be used together" + see("names"));
}

TEST(CliNames, WithoutLayerEveryTypeIsListed) {
    const CommandResult r = cli({"names", kMulti, "ball*"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "79b62f5e  crypto_asset  ball_asset\n");
    // A pattern that matches nothing names the types it searched.
    const CommandResult nothing = cli({"names", kMulti, "nothing*"});
    EXPECT_EQ(nothing.exit_code, 1);
    EXPECT_EQ(nothing.err, "cryptomatte: warning: " + kMulti +
                               ": nothing* matches no name in crypto_asset, crypto_material or crypto_object\n");
    // Names of several types line up: the type column is as wide as the longest type shown.
    const CommandResult both = cli({"names", kMulti, "ball*", "/shop/mat1*"});
    EXPECT_EQ(both.out, "79b62f5e  crypto_asset     ball_asset\n"
                        "ff43f211  crypto_material  /shop/mat1/standard_surface1\n");
    const CommandResult json = cli({"names", kMulti, "--json"});
    ASSERT_EQ(json.exit_code, 0) << json.err;
    const auto files = nlohmann::json::parse(json.out)["files"];
    EXPECT_TRUE(files[0]["layer"].is_null());
    EXPECT_EQ(files[0]["names"][0]["type"], "crypto_asset");
    EXPECT_EQ(files[0]["names"][0]["name"], "ball_asset");
    EXPECT_EQ(files[0]["names"].back()["type"], "crypto_object");
}

TEST(CliInfo, ProblemsAlsoGoToStderrInTheOneLineForm) {
    TempDir dir;
    SyntheticExr spec;
    spec.rank_type = Imf::HALF;
    spec.with_metadata(R"({"a": "3f800000"})");
    const std::string half = (dir / "half.exr").string();
    write_exr(half, spec);
    const CommandResult r = cli({"info", half});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.out.find("    error: "), std::string::npos) << r.out;
    const std::string line = r.out.substr(r.out.find("    error: ") + 11);
    EXPECT_EQ(r.err, "cryptomatte: error: " + half + ": CryptoObject: " + line);
}

TEST(CliEncrypt, MattesOfAnotherSizeOrWindowAreRefused) {
    TempDir dir;
    const std::string small = (dir / "small.png").string(), large = (dir / "large.png").string();
    ASSERT_EQ(cli({"extract", kSpecial, "-s", "*", "-o", small}).exit_code, 0);
    ASSERT_EQ(cli({"extract", kCornell, "-s", "*", "-o", large}).exit_code, 0);
    const std::string out = (dir / "e.exr").string();
    const CommandResult two = cli({"encrypt", "--add", "hero=" + small, "--add", "box=" + large, "-o", out});
    EXPECT_EQ(two.exit_code, 1);
    EXPECT_EQ(two.err, "cryptomatte: error: " + large +
                           ": CryptoObject: Encryptomatte: the matte is 960x540 but the image is 64x64; every "
                           "matte must have the image's size\n");
    const CommandResult into = cli({"encrypt", "--into", kSpecial, "-l", "special_chars", "--add", "box=" + large, "-o", out});
    EXPECT_EQ(into.exit_code, 1);
    EXPECT_EQ(into.err, "cryptomatte: error: " + large +
                            ": special_chars: Encryptomatte: the matte is 960x540 but the image is 64x64; every "
                            "matte must have the image's size\n");
    // The same size elsewhere: the windows are named.
    SyntheticExr at_origin;
    at_origin.with_metadata(R"({"a": "3f800000"})");
    write_exr(dir / "origin.exr", at_origin);
    SyntheticExr shifted = at_origin;
    shifted.display = shifted.data = Box{2, 2, 9, 7};
    write_exr(dir / "shifted.exr", shifted);
    const CommandResult moved = cli({"encrypt", "--add", "a=" + (dir / "origin.exr").string() + ":CryptoObject00.G",
                                     "--add", "b=" + (dir / "shifted.exr").string() + ":CryptoObject00.G", "-o", out});
    EXPECT_EQ(moved.exit_code, 1);
    EXPECT_EQ(moved.err, "cryptomatte: error: " + (dir / "shifted.exr").string() +
                             ": CryptoObject: Encryptomatte: the matte's display window (2, 2) - (9, 7) is not the "
                             "image's (0, 0) - (7, 5)\n");
    EXPECT_FALSE(fs::exists(out));
}

TEST(CliTypes, LooseTypeNamesAndDidYouMeanNamingL) {
    TempDir dir;
    SyntheticExr spec;
    spec.type_name = "ViewLayer.CryptoObject";
    spec.with_metadata(R"({"a": "3f800000"})");
    spec.pixel = [](int, int) { return RankList{{0x3f800000u, 1.0f}}; };
    const std::string path = (dir / "blender.exr").string();
    write_exr(path, spec);
    const std::string out = (dir / "a.exr").string();
    const CommandResult loose = cli({"extract", path, "-l", "crypto_object", "-s", "a", "-o", out});
    EXPECT_EQ(loose.exit_code, 0) << loose.err;
    EXPECT_TRUE(loose.err.empty());
    const CommandResult typo = cli({"extract", path, "-l", "CryptoObjct", "-s", "a", "-o", (dir / "b.exr").string()});
    EXPECT_EQ(typo.exit_code, 1);
    EXPECT_EQ(typo.err, "cryptomatte: error: " + path +
                            ": CryptoObjct: no such Cryptomatte type; did you mean ViewLayer.CryptoObject? (with -l)\n");
    const CommandResult key = cli({"key", path, "-l", "CryptoObject", "-s", "a", "-o", (dir / "k.exr").string()});
    EXPECT_EQ(key.exit_code, 0) << key.err;
}

TEST(CliInfo, ATruncatedFileIsIncompleteForInfoAndLint) {
    TempDir dir;
    SyntheticExr spec;
    spec.display = spec.data = Box{0, 0, 63, 63};
    spec.compression = Imf::NO_COMPRESSION;
    spec.write_preview = false;
    spec.with_metadata(R"({"a": "3f800000"})");
    spec.pixel = [](int, int) { return RankList{{0x3f800000u, 1.0f}}; };
    const fs::path path = dir / "died.exr";
    write_exr(path, spec);
    fs::resize_file(path, fs::file_size(path) / 2);
    const std::string reason = "part 0 is incomplete: 33 of 64 chunks are missing (a render that died?)";

    const CommandResult info = cli({"info", path.string()});
    EXPECT_EQ(info.exit_code, 1);
    EXPECT_EQ(info.err, "cryptomatte: error: " + path.string() + ": " + reason + "\n");
    EXPECT_NE(info.out.find("  error: " + reason + "\n"), std::string::npos) << info.out;

    const CommandResult lint = cli({"lint", path.string(), "--ignore", "manifest-id-mismatch"});
    EXPECT_EQ(lint.exit_code, 1);
    EXPECT_EQ(lint.out, path.string() + ": error: " + reason + " [incomplete]\n");
    // extract still fails clearly.
    EXPECT_EQ(cli({"extract", path.string(), "-s", "a", "-o", (dir / "m.exr").string()}).exit_code, 1);
}

TEST(CliLint, UnknownIdsAlsoWithAnEmptyManifest) {
    TempDir dir;
    SyntheticExr spec;
    spec.with_metadata("{}");
    spec.write_preview = false;
    spec.pixel = [](int, int) { return RankList{{0x3f800000u, 1.0f}}; };
    const std::string path = (dir / "empty.exr").string();
    write_exr(path, spec);
    const CommandResult r = cli({"lint", path});
    EXPECT_EQ(r.exit_code, 3);
    EXPECT_EQ(r.out, path + ": CryptoObject: warning: 1 IDs in the pixels are not in the manifest: 3f800000 [unknown-ids]\n");
    const CommandResult ignored = cli({"lint", path, "--ignore", "unknown-ids"});
    EXPECT_EQ(ignored.exit_code, 0);
    EXPECT_EQ(ignored.out, path + ": clean\n");
    const CommandResult strict = cli({"lint", path, "--strict"});
    EXPECT_EQ(strict.exit_code, 1);
}

TEST(CliLint, CoverageToleranceAndInfosStayClean) {
    TempDir dir;
    SyntheticExr spec;
    spec.with_metadata(R"({"a": "3f800000", "b": "40000000"})");
    spec.pixel = [](int x, int) { return x == 0 ? RankList{{0x3f800000u, 0.6f}, {0x40000000u, 0.5f}} : RankList{{0x3f800000u, 1.0f}}; };
    const std::string path = (dir / "blender.exr").string();
    write_exr(path, spec);
    const CommandResult r = cli({"lint", path, "--ignore", "manifest-id-mismatch"});
    EXPECT_EQ(r.exit_code, 3);
    EXPECT_NE(r.out.find(": CryptoObject: warning: 6 pixels have coverage summing above 1 (up to 1.1000) [coverage-above-one]\n"),
              std::string::npos) << r.out;
    const CommandResult tolerant = cli({"lint", path, "--coverage-tolerance", "0.2", "--ignore", "manifest-id-mismatch"});
    EXPECT_EQ(tolerant.exit_code, 0) << tolerant.out;
    // The preview layer is an info: said, and the file is still clean.
    EXPECT_EQ(tolerant.out.substr(tolerant.out.rfind('\n', tolerant.out.size() - 2) + 1), path + ": clean\n");
    EXPECT_NE(tolerant.out.find("[preview-layer]\n"), std::string::npos) << tolerant.out;
    EXPECT_EQ(cli({"lint", path, "--coverage-tolerance", "-1"}).exit_code, 2);
}

TEST(CliLint, ASequenceReportsItsMissingFrames) {
    TempDir dir;
    fs::copy_file(kSpecial, dir / "shot.1001.exr");
    fs::copy_file(kSpecial, dir / "shot.1004.exr");
    const std::string pattern = (dir / "shot.####.exr").string();
    const CommandResult r = cli({"lint", pattern});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.out.find(pattern + ": error: 2 frames missing in 1001-1004: 1002-1003 [missing-frames]\n"), std::string::npos)
        << r.out;
}

TEST(CliExtract, NamesAsFileAndChannelNamesNeverCollide) {
    TempDir dir;
    const CommandResult split = cli({"extract", kSpecial, "--all", "-o", (dir / "{name}.png").string()});
    ASSERT_EQ(split.exit_code, 0) << split.err;
    std::set<std::string> files;
    for (const auto& e : fs::directory_iterator(dir.path())) files.insert(e.path().filename().string());
    // равнина sanitises to underscores only: its ID tells it apart.
    EXPECT_EQ(files, (std::set<std::string>{"_9623511e.png", "name_containing_a__quote___.png", "name_containing_slash.png",
                                            "name__with__comma.png"}));
    const std::string all = (dir / "all.exr").string();
    const CommandResult prefixed = cli({"extract", kSpecial, "--all", "--prefix", "matte.", "-o", all});
    ASSERT_EQ(prefixed.exit_code, 0) << prefixed.err;
    const OIIO::ImageSpec spec = OIIO::ImageBuf(all).spec();
    EXPECT_EQ(std::set<std::string>(spec.channelnames.begin(), spec.channelnames.end()),
              (std::set<std::string>{"matte._9623511e", "matte.name_containing_a__quote___", "matte.name_containing_slash",
                                     "matte.name__with__comma"}));
    EXPECT_EQ(spec.get_string_attribute("decryptomatte/channel/matte._9623511e"), "равнина");
    const CommandResult bad = cli({"extract", kSpecial, "--all", "--prefix", "a b", "-o", all});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_EQ(bad.err, "cryptomatte: error: extract: --prefix: Decryptomatte: the channel prefix 'a b' may hold only letters, "
                       "digits, '_' and '.'" + see("extract"));
}

TEST(CliFarm, SkipExistingLeavesFinishedOutputsAndRedoesPartialOnes) {
    TempDir dir;
    const fs::path out = dir / "m.exr";
    ASSERT_EQ(cli({"extract", kCornell, "-s", "*", "-o", out.string()}).exit_code, 0);
    const auto size = fs::file_size(out);
    const auto written = fs::last_write_time(out);
    const CommandResult skipped = cli({"extract", kCornell, "-s", "*", "--skip-existing", "-o", out.string()});
    EXPECT_EQ(skipped.exit_code, 0);
    EXPECT_EQ(skipped.err, "cryptomatte: " + out.string() + ": exists and is complete; skipped (--skip-existing)\n");
    EXPECT_EQ(fs::last_write_time(out), written);
    // A partial file (a task killed while copying) is redone.
    fs::resize_file(out, size / 2);
    const CommandResult redone = cli({"extract", kCornell, "-s", "*", "--skip-existing", "-o", out.string()});
    EXPECT_EQ(redone.exit_code, 0);
    EXPECT_TRUE(redone.err.empty()) << redone.err;
    EXPECT_EQ(fs::file_size(out), size);

    const fs::path keyed = dir / "k.png";
    ASSERT_EQ(cli({"key", kSpecial, "--remove-channels", "-o", keyed.string()}).exit_code, 0);
    const CommandResult key = cli({"key", kSpecial, "--remove-channels", "--skip-existing", "-o", keyed.string()});
    EXPECT_EQ(key.exit_code, 0);
    EXPECT_EQ(key.err, "cryptomatte: " + keyed.string() + ": exists and is complete; skipped (--skip-existing)\n");
}

TEST(CliFarm, JsonCarriesASchemaVersionAndCodes) {
    TempDir dir;
    SyntheticExr spec;
    spec.rank_type = Imf::HALF;
    spec.with_metadata(R"({"a": "3f800000"})");
    const std::string half = (dir / "half.exr").string();
    write_exr(half, spec);
    const CommandResult r = cli({"info", "--json", half});
    EXPECT_EQ(r.exit_code, 1);
    const auto json = nlohmann::json::parse(r.out);
    EXPECT_EQ(json["schema_version"], 1);
    const auto& diagnostics = json["files"][0]["diagnostics"];
    ASSERT_EQ(diagnostics.size(), 1u) << diagnostics;
    EXPECT_EQ(diagnostics[0]["severity"], "error");
    EXPECT_EQ(diagnostics[0]["code"], "half-ranks");
    EXPECT_EQ(diagnostics[0]["layer"], "CryptoObject");
    for (const char* command : {"names", "lint"})
        EXPECT_EQ(nlohmann::json::parse(cli({command, kSpecial, "--json"}).out)["schema_version"], 1) << command;

    // A frame that failed carries a code too.
    const std::pair<std::vector<std::string>, std::string> failures[] = {
        {{"pick", half, "0", "0", "--json"}, "half-ranks"},
        {{"names", kMulti, "-l", "nope", "--json"}, "unknown-type"},
        {{"names", kSpecial, "box*", "--strict", "--json"}, "no-match"},
        {{"names", (dir / "missing.exr").string(), "--json"}, "not-found"},
        {{"names", dir.path().string(), "--json"}, "not-a-file"},
        {{"pick", (fs::path(CRYPTOMATTE_SOURCE_DIR) / "README.md").string(), "0", "0", "--json"}, "not-exr"},
    };
    for (const auto& [args, code] : failures) {
        const CommandResult failed = cli(args);
        EXPECT_EQ(failed.exit_code, 1) << code;
        const auto file = nlohmann::json::parse(failed.out)["files"][0];
        EXPECT_EQ(file["error_code"], code) << file;
        EXPECT_TRUE(file["error"].is_string());
    }
}

TEST(CliEncrypt, ALooseLayerNameExtendsTheTypeItMatches) {
    TempDir dir;
    SyntheticExr spec;
    spec.type_name = "ViewLayer.CryptoObject";
    spec.with_metadata(R"({"a": "3f800000"})");
    spec.pixel = [](int, int) { return RankList{{0x3f800000u, 1.0f}}; };
    const std::string path = (dir / "blender.exr").string();
    write_exr(path, spec);
    const std::string matte = (dir / "m.png").string();
    ASSERT_EQ(cli({"extract", path, "-s", "a", "-o", matte}).exit_code, 0);
    const std::string out = (dir / "e.exr").string();
    const CommandResult r = cli({"encrypt", "--into", path, "-l", "crypto_object", "--add", "hero=" + matte, "-o", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const CommandResult names = cli({"names", out});
    EXPECT_EQ(names.exit_code, 0) << names.err;
    // One type, extended: its name and the new name, not a second type "crypto_object".
    EXPECT_EQ(names.out, "3f800000  a\n" + id_to_hex(id_from_name("hero")) + "  hero\n");
}

TEST(CliNames, ATypeThatCannotBeDecodedIsSaidNotDropped) {
    TempDir dir;
    SyntheticExr spec;
    spec.with_metadata(R"({"a": "3f800000"})");
    add_undecodable_type(spec);
    const std::string path = (dir / "two.exr").string();
    write_exr(path, spec);
    const CommandResult r = cli({"names", path});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.out, "3f800000  a\n");
    EXPECT_EQ(r.err, "cryptomatte: warning: " + path +
                         ": CryptoMaterial: not listed: unsupported hash 'md5' (only 'MurmurHash3_32' is defined)\n");
    EXPECT_EQ(cli({"names", path, "--strict"}).exit_code, 1);
}

TEST(CliExtract, EmptyMattesOfTheCroppedLayoutsAreListed) {
    // multichannel.exr's crypto_object names 407 objects, 107 of which no pixel holds.
    TempDir dir;
    const std::string parts = (dir / "parts.exr").string();
    const CommandResult r = cli({"extract", kMulti, "-l", "crypto_object", "--all", "--layout", "parts", "--half", "-o", parts});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.out.starts_with(parts + ": 107 of 407 mattes are 0 everywhere, written with a one-pixel window: "))
        << r.out;
    EXPECT_TRUE(r.out.ends_with(", ...\n")) << r.out;
    EXPECT_TRUE(fs::exists(parts));
    // The full-frame channels layout writes them as they are, zeros, and says nothing.
    const CommandResult channels = cli({"extract", kMulti, "-l", "crypto_object", "--all", "-o", (dir / "c.exr").string()});
    EXPECT_EQ(channels.exit_code, 0) << channels.err;
    EXPECT_EQ(channels.out, "");
}

// Ctrl-C (or a farm's SIGTERM) in the middle of a write: the process ends by the signal, and
// neither the output nor its hidden temporary file is left in the folder.
TEST(Cli, InterruptedWriteLeavesNothingBehind) {
    TempDir dir;
    fs::create_directory(dir / "in");
    fs::create_directory(dir / "out");
    // 256 names over 1024x1024: --all writes 1 GB of raw mattes, seconds of PIZ.
    nlohmann::json manifest = nlohmann::json::object();
    std::vector<Id> ids;
    for (int i = 0; i < 256; ++i) {
        const std::string name = fmt::format("block{:03}", i);
        ids.push_back(id_from_name(name));
        manifest[name] = id_to_hex(ids.back());
    }
    SyntheticExr spec;
    spec.display = spec.data = Box{0, 0, 1023, 1023};
    spec.rank_count = 2;
    spec.with_metadata(manifest.dump());
    spec.pixel = [&](int x, int y) { return RankList{{ids[static_cast<std::size_t>((y / 64) * 16 + x / 64)], 1.0f}}; };
    const fs::path input = dir / "in" / "big.exr";
    write_exr(input, spec);
    const std::string output = (dir / "out" / "all.exr").string();
    for (int signal : {SIGINT, SIGTERM}) {
        SCOPED_TRACE(signal);
        const std::vector<std::string> args = {CRYPTOMATTE_CLI, "extract", input.string(), "--all", "--compression",
                                               "piz", "-o", output};
        std::vector<char*> argv;
        for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        pid_t pid = 0;
        ASSERT_EQ(posix_spawn(&pid, CRYPTOMATTE_CLI, nullptr, nullptr, argv.data(), environ), 0);
        // Signalled as soon as its temporary appears.
        bool seen = false;
        int status = 0;
        for (int wait = 0; wait < 60000 && !seen; ++wait) {
            for (const fs::directory_entry& e : fs::directory_iterator(dir / "out"))
                seen = seen || e.path().filename().string().starts_with(".all.tmp");
            if (seen) break;
            ASSERT_EQ(waitpid(pid, &status, WNOHANG), 0) << "finished before its temporary file was seen";
            usleep(1000);
        }
        ASSERT_TRUE(seen);
        kill(pid, signal);
        ASSERT_EQ(waitpid(pid, &status, 0), pid);
        EXPECT_TRUE(WIFSIGNALED(status));
        if (WIFSIGNALED(status)) EXPECT_EQ(WTERMSIG(status), signal);
        EXPECT_TRUE(fs::is_empty(dir / "out"));
        EXPECT_TRUE(fs::exists(input));
    }
}
