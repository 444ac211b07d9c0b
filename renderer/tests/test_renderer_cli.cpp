// The cryptomatte-render command: usage, exact error lines, exit codes, no partial output,
// stats, the progress bar's rules, and the output variants as the decoder sees them.
#include "support/run_command.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/file.h>
#include <cryptomatte/rank_image.h>
#include <cryptomatte/render/progress.h>

#include <ImfChannelList.h>
#include <ImfHeader.h>
#include <ImfMultiPartInputFile.h>
#include <ImfStringAttribute.h>

#include <gtest/gtest.h>

#include <cctype>
#include <fstream>
#include <iterator>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

const std::string kRender = CRYPTOMATTE_RENDER;

const char* kScene = R"({
  "camera": {"resolution": [24, 16], "position": [0, 0, 4], "look_at": [0, 0, 0], "fov": 45},
  "render": {"samples": 2},
  "materials": [{"name": "lib:red", "colour": [1, 0, 0]}, {"name": "veil", "opacity": 0.5}],
  "objects": [
    {"name": "toys:ball", "material": "lib:red", "sphere": {"radius": 1}},
    {"name": "/set/card", "material": "veil", "quad": {"size": 1.5}, "transform": {"translate": [0.5, 0, 1]}}
  ]
})";

fs::path write_scene(const TempDir& dir, const std::string& text = kScene,
                     const std::string& name = "scene.json") {
    std::ofstream(dir / name) << text;
    return dir / name;
}

std::string read_file(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

std::set<std::string> listing(const fs::path& folder) {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder)) names.insert(entry.path().filename());
    return names;
}

}  // namespace

TEST(RenderCommand, UsageHelpAndVersion) {
    const CommandResult none = run_command(kRender, {});
    EXPECT_EQ(none.exit_code, 2);
    EXPECT_NE(none.err.find("SCENE"), std::string::npos);
    const CommandResult help = run_command(kRender, {"--help"});
    EXPECT_EQ(help.exit_code, 0);
    EXPECT_NE(help.out.find("--sidecar"), std::string::npos);
    EXPECT_NE(help.out.find("exact visible area"), std::string::npos) << help.out;
    EXPECT_NE(help.out.find("--method"), std::string::npos);
    // Every option the help lists is in docs/renderer.md's table.
    std::ifstream doc(fs::path(CRYPTOMATTE_SOURCE_DIR) / "docs/renderer.md");
    const std::string docs((std::istreambuf_iterator<char>(doc)), std::istreambuf_iterator<char>());
    for (std::size_t at = help.out.find("--"); at != std::string::npos; at = help.out.find("--", at + 2)) {
        std::size_t end = at + 2;
        while (end < help.out.size() && (std::isalnum(static_cast<unsigned char>(help.out[end])) || help.out[end] == '-'))
            ++end;
        const std::string option = help.out.substr(at, end - at);
        if (option == "--" || option == "--help" || option == "--version") continue;
        const bool listed = docs.find("`" + option) != std::string::npos || docs.find(", " + option + " ") != std::string::npos;
        EXPECT_TRUE(listed) << option << " is not in docs/renderer.md";
    }
    const CommandResult version = run_command(kRender, {"--version"});
    EXPECT_EQ(version.exit_code, 0);
    EXPECT_EQ(version.out.rfind("cryptomatte-render ", 0), 0u) << version.out;
    const CommandResult no_output = run_command(kRender, {"scene.json"});
    EXPECT_EQ(no_output.exit_code, 2);
    EXPECT_NE(no_output.err.find("--output is required"), std::string::npos) << no_output.err;
}

TEST(RenderCommand, RendersWithStatsOnStderrAndInTheHeader) {
    TempDir dir;
    const fs::path scene = write_scene(dir);
    const CommandResult r =
        run_command(kRender, {scene.string(), "-o", (dir / "out.exr").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.out.empty());
    EXPECT_NE(r.err.find("24x16, data window 0,0 to 23,15; scanline, exact coverage, gaussian 2 filter, "
                         "6 ranks, background explicit"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find(" visible fragments, "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("CryptoObject: 2 names, up to 3 IDs in a pixel; dropped coverage 0 over 0 "
                         "pixels"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("wrote " + (dir / "out.exr").string()), std::string::npos);
    // stderr is a pipe here: no progress bar.
    EXPECT_EQ(r.err.find('\r'), std::string::npos);

    Imf::MultiPartInputFile in((dir / "out.exr").c_str());
    const auto* filter = in.header(0).findTypedAttribute<Imf::StringAttribute>("render/filter");
    ASSERT_NE(filter, nullptr);
    EXPECT_EQ(filter->value(), "gaussian 2");
    const auto* dropped = in.header(0).findTypedAttribute<Imf::StringAttribute>(
        "render/CryptoObject/droppedCoverage");
    ASSERT_NE(dropped, nullptr);
    EXPECT_EQ(dropped->value(), "0");
    const auto* method = in.header(0).findTypedAttribute<Imf::StringAttribute>("render/method");
    ASSERT_NE(method, nullptr);
    EXPECT_EQ(method->value(), "scanline");
    const auto* samples = in.header(0).findTypedAttribute<Imf::StringAttribute>("render/samples");
    ASSERT_NE(samples, nullptr);
    EXPECT_EQ(samples->value(), "exact");

    const CryptomatteFile file = CryptomatteFile::open(dir / "out.exr");
    EXPECT_EQ(file.types().size(), 3u);
    EXPECT_TRUE(file.type("CryptoAsset").manifest->find("toys").has_value());
    EXPECT_TRUE(file.type("CryptoAsset").manifest->find("/set").has_value());
    EXPECT_TRUE(file.type("CryptoObject").manifest->find("card").has_value());
    EXPECT_TRUE(file.type("CryptoMaterial").manifest->find("red").has_value());
}

TEST(RenderCommand, TheRayCasterOnRequestSaysItSamples) {
    TempDir dir;
    const CommandResult r = run_command(
        kRender, {write_scene(dir).string(), "-o", (dir / "out.exr").string(), "--method", "raycast"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("24x16, data window 0,0 to 23,15; ray cast, 2x2 samples per pixel, gaussian 2 filter"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find(" camera rays, "), std::string::npos) << r.err;
    Imf::MultiPartInputFile in((dir / "out.exr").c_str());
    EXPECT_EQ(in.header(0).findTypedAttribute<Imf::StringAttribute>("render/method")->value(), "raycast");
    EXPECT_EQ(in.header(0).findTypedAttribute<Imf::StringAttribute>("render/samples")->value(), "2x2");
    const CommandResult bad = run_command(kRender, {write_scene(dir).string(), "-o", (dir / "bad.exr").string(),
                                                    "--method", "sampling"});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("--method"), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(dir / "bad.exr"));
}

TEST(RenderCommand, QuietPrintsNothing) {
    TempDir dir;
    const CommandResult r = run_command(
        kRender, {write_scene(dir).string(), "-o", (dir / "out.exr").string(), "--quiet"});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(r.out, "");
}

TEST(RenderCommand, UsageErrorsAreOneLineNamingTheOption) {
    TempDir dir;
    const fs::path scene = write_scene(dir);
    const std::string out = (dir / "x.exr").string();
    const CommandResult bad = run_command(kRender, {scene.string(), "-o", out, "--compression", "dwaa"});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_EQ(bad.err, "cryptomatte-render: error: --compression: dwaa not in {none,rle,zips,zip,piz}; "
                       "see 'cryptomatte-render --help'\n");
    const CommandResult twice = run_command(kRender, {scene.string(), "-o", out, "-o", out});
    EXPECT_EQ(twice.exit_code, 2);
    EXPECT_EQ(twice.err, "cryptomatte-render: error: --output may be given only once; see 'cryptomatte-render --help'\n");
    EXPECT_EQ(listing(dir.path()), (std::set<std::string>{"scene.json"}));
}

TEST(RenderCommand, AnOutputThatIsNotExrIsRefusedBeforeRendering) {
    TempDir dir;
    const fs::path scene = write_scene(dir);
    for (const char* name : {"x.png", "x.foo"}) {
        const std::string out = (dir / name).string();
        const CommandResult r = run_command(kRender, {scene.string(), "-o", out});
        EXPECT_EQ(r.exit_code, 2);
        EXPECT_EQ(r.err, "cryptomatte-render: error: " + out +
                             (name[2] == 'p' ? ": cryptomatte-render writes Cryptomatte ranks and manifests; only .exr holds them"
                                             : ": unknown output extension .foo (use .exr, .png, .tif)") +
                             "; see 'cryptomatte-render --help'\n");
    }
    EXPECT_EQ(listing(dir.path()), (std::set<std::string>{"scene.json"}));
}

TEST(RenderCommand, ErrorsAreOneLineNamingFileAndField) {
    TempDir dir;
    const std::string out = (dir / "out.exr").string();
    CommandResult r = run_command(kRender, {(dir / "missing.json").string(), "-o", out});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.err,
              "cryptomatte-render: error: " + (dir / "missing.json").string() + ": no such file\n");

    const fs::path typo =
        write_scene(dir, R"({"objects": [{"name": "a", "materal": "m", "sphere": {"radius": 1}}]})",
                    "typo.json");
    r = run_command(kRender, {typo.string(), "-o", out});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.err, "cryptomatte-render: error: " + typo.string() +
                         ": /objects/0/materal: unknown key 'materal' (expected one of: name, "
                         "material, transform, sphere, quad, disc, mesh)\n");

    const fs::path scene = write_scene(dir);
    r = run_command(kRender, {scene.string(), "-o", out, "--filter", "mitchell"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err,
              "cryptomatte-render: error: --filter: unknown filter 'mitchell'; use box, "
              "triangle, gaussian or blackman_harris\n");
    r = run_command(kRender, {scene.string(), "-o", out, "--resolution", "12by4"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err,
              "cryptomatte-render: error: --resolution: expected WIDTHxHEIGHT, not '12by4'\n");
    r = run_command(kRender, {scene.string(), "-o", out, "--crop", "0,0,30,30"});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.err, "cryptomatte-render: error: " + scene.string() +
                         ": /render/crop: the crop 0,0 to 30,30 must lie inside the 24x16 image\n");
    EXPECT_EQ(listing(dir.path()), (std::set<std::string>{"scene.json", "typo.json"}));
}

TEST(RenderCommand, NeverOverwritesTheSceneOrLeavesAPartialOutput) {
    TempDir dir;
    const fs::path scene = write_scene(dir);
    // The scene is never an .exr, so its extension alone refuses it now.
    CommandResult r = run_command(kRender, {scene.string(), "-o", scene.string()});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "cryptomatte-render: error: " + scene.string() +
                         ": unknown output extension .json (use .exr, .png, .tif); see 'cryptomatte-render --help'\n");
    EXPECT_EQ(read_file(scene), kScene);

    // A folder that cannot be made (the scene is in the way): nothing rendered, nothing written.
    r = run_command(kRender, {scene.string(), "-o", (dir / "scene.json" / "out.exr").string()});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("cannot make the output folder"), std::string::npos) << r.err;
    EXPECT_EQ(listing(dir.path()), std::set<std::string>{"scene.json"});
}

TEST(RenderCommand, VariantsAsTheDecoderSeesThem) {
    TempDir dir;
    const fs::path scene = write_scene(dir);
    const auto render = [&](const std::string& name, std::vector<std::string> flags) {
        std::vector<std::string> args = {scene.string(), "-o", (dir / name).string(), "--quiet"};
        args.insert(args.end(), flags.begin(), flags.end());
        const CommandResult r = run_command(kRender, args);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return dir / name;
    };
    // Sidecars beside the EXR, Arnold's naming.
    const fs::path sidecar = render("side.exr", {"--sidecar"});
    EXPECT_TRUE(fs::exists(dir / "side.CryptoObject.json"));
    EXPECT_EQ(CryptomatteFile::open(sidecar).type("CryptoAsset").manifest_source,
              ManifestSource::Sidecar);

    // Multi-part, lower-case suffixes, a crop, omitted background, 3 ranks, one type.
    const fs::path parts =
        render("parts.exr", {"--multi-part", "--suffixes", "rgba", "--crop", "2,3,20,12",
                             "--background", "omit", "--ranks", "3", "--types", "CryptoMaterial"});
    const CryptomatteFile file = CryptomatteFile::open(parts);
    EXPECT_EQ(file.part_count(), 2);
    const CryptomatteType& type = file.type("CryptoMaterial");
    EXPECT_EQ(type.rank_count(), 3u);
    EXPECT_EQ(type.layout.ranks[0].id.name, "CryptoMaterial00.r");
    EXPECT_EQ(type.data_window, (Box{2, 3, 20, 12}));
    EXPECT_EQ(type.display_window, (Box{0, 0, 23, 15}));
    const RankImage ranks = read_ranks(file, type);
    for (std::size_t r = 0; r < ranks.rank_count(); ++r)
        for (std::size_t i = 0; i < ranks.plane_size(); ++i)
            if (ranks.coverages(r)[i] > 0.0f)
                EXPECT_NE(id_from_float(ranks.ids(r)[i]), kBackgroundId);

    // Half ranks: written, and refused by the decoder.
    const fs::path half = render("half.exr", {"--half-ranks"});
    const CryptomatteFile halves = CryptomatteFile::open(half);
    EXPECT_FALSE(halves.types()[0].usable());
    EXPECT_NE(halves.types()[0].problem.find("half float"), std::string::npos);

    // Beauty only.
    const fs::path beauty = render("beauty.exr", {"--types", "none"});
    Imf::MultiPartInputFile in(beauty.c_str());
    EXPECT_NE(in.header(0).channels().findChannel("R"), nullptr);
    EXPECT_EQ(in.header(0).channels().findChannel("CryptoObject00.R"), nullptr);
}

TEST(ProgressBar, DrawsOnlyAfterTheDelayAndClearsItsLine) {
    TempDir dir;
    const fs::path path = dir / "progress.txt";
    {
        std::FILE* f = std::fopen(path.c_str(), "w");
        {
            render::ProgressBar quick(f, 1e9);
            quick.update(0.5);
            quick.finish();
        }
        std::fclose(f);
    }
    EXPECT_EQ(read_file(path), "");
    {
        std::FILE* f = std::fopen(path.c_str(), "w");
        {
            render::ProgressBar slow(f, 0.0);
            slow.update(0.25);
            slow.update(0.25);  // unchanged: not redrawn
            slow.update(1.0);
        }
        std::fclose(f);
    }
    const std::string text = read_file(path);
    EXPECT_NE(text.find("[##########..............................]  25%"), std::string::npos)
        << text;
    EXPECT_NE(text.find("100%"), std::string::npos);
    EXPECT_EQ(text.back(), '\r');  // the line is cleared at the end
}
