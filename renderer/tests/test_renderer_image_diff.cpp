// Image-diff tests of small renders of the bundled scenes against stored references in
// renderer/tests/ref/, in the style of OpenImageIO's testsuite. Beauty is compared per
// channel with OIIO; the Cryptomatte types by what they mean, with cryptomatte::diff (every
// name's matte, the totals, the manifests), never channel by channel, so a layout variant must
// match the plain reference.
// References are rewritten only on purpose, by `test_renderer_image_diff
// --regenerate-references` (scripts/regenerate-references), a mode that runs no test.
#include "support/run_command.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/diff.h>
#include <cryptomatte/file.h>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <gtest/gtest.h>

#include <iostream>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = fs::path(CRYPTOMATTE_SOURCE_DIR) / "samples/scenes";
const fs::path kReferences = fs::path(CRYPTOMATTE_SOURCE_DIR) / "renderer/tests/ref";

struct RenderCase {
    const char* name;       // the case
    const char* scene;      // in samples/scenes
    const char* reference;  // in renderer/tests/ref
    std::vector<std::string> args;
};

// Small and few samples: the references stay tiny and the suite quick.
const std::vector<std::string> kSmall = {"--resolution", "40x24", "--samples", "3"};

std::vector<std::string> small_with(std::vector<std::string> more) {
    std::vector<std::string> args = kSmall;
    args.insert(args.end(), more.begin(), more.end());
    return args;
}

const RenderCase kCases[] = {
    {"dof", "dof.json", "dof.exr", kSmall},
    {"grass", "grass.json", "grass.exr", kSmall},
    {"motion", "motion.json", "motion.exr", kSmall},
    {"assets", "assets.json", "assets.exr", kSmall},
    // The ray caster keeps references of its own: it is the independent second method.
    {"assets_raycast", "assets.json", "assets_raycast.exr", small_with({"--method", "raycast"})},
    {"grass_raycast", "grass.json", "grass_raycast.exr", small_with({"--method", "raycast"})},
    // Another layout of the same pixels must compare equal to the plain reference.
    {"assets_variants", "assets.json", "assets.exr",
     small_with({"--multi-part", "--suffixes", "red/green/blue/alpha", "--manifest-hex", "raw_hash",
                 "--sidecar", "--compression", "piz", "--threads", "1"})},
};

// Names the case in test listings instead of dumping its bytes.
void PrintTo(const RenderCase& c, std::ostream* os) { *os << c.name; }

class RendererImageDiff : public testing::TestWithParam<RenderCase> {};

// Renders the case into `output`.
CommandResult run_case(const RenderCase& c, const fs::path& output) {
    std::vector<std::string> args = {(kScenes / c.scene).string(), "-o", output.string(), "--quiet"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    return run_command(CRYPTOMATTE_RENDER, args);
}

}  // namespace

TEST_P(RendererImageDiff, MatchesReference) {
    const RenderCase& c = GetParam();
    TempDir dir;
    const fs::path output = dir / c.reference;
    const CommandResult r = run_case(c, output);
    ASSERT_EQ(r.exit_code, 0) << r.err;

    const fs::path reference = kReferences / c.reference;
    ASSERT_TRUE(fs::exists(reference)) << "missing reference " << reference
                                       << "; write it on purpose with scripts/regenerate-references";

    // Beauty: float rounding only.
    OIIO::ImageBuf actual(output.string());
    OIIO::ImageBuf expected(reference.string());
    ASSERT_TRUE(actual.read(0, 0, 0, 4, true, OIIO::TypeDesc::FLOAT)) << actual.geterror();
    ASSERT_TRUE(expected.read(0, 0, 0, 4, true, OIIO::TypeDesc::FLOAT)) << expected.geterror();
    ASSERT_EQ(actual.spec().channel_name(3), "A");
    OIIO::ROI rgba = expected.roi();
    rgba.chbegin = 0;
    rgba.chend = 4;
    ASSERT_EQ(actual.roi(), expected.roi());
    const auto beauty = OIIO::ImageBufAlgo::compare(actual, expected, 1e-5f, 1e-5f, rgba);
    EXPECT_EQ(beauty.nfail, 0u) << "beauty: max error " << beauty.maxerror << " at " << beauty.maxx
                                << "," << beauty.maxy;

    // Cryptomatte: every name's matte and the totals within 1e-6 (float rounding only), the same
    // names with the same IDs, the same types.
    const CryptomatteFile got = CryptomatteFile::open(output);
    const CryptomatteFile want = CryptomatteFile::open(reference);
    const DiffReport report = diff(got, want);
    EXPECT_EQ(report.verdict, DiffVerdict::Pass) << to_json(report);
    EXPECT_EQ(report.types.size(), want.types().size());
    for (const TypeDiff& t : report.types) {
        SCOPED_TRACE(t.type);
        EXPECT_EQ(got.type(t.type).metadata.key, want.type(t.type).metadata.key);
        EXPECT_EQ(t.names.size(), want.type(t.type).manifest->size());
        EXPECT_GT(t.totals.sum_b, 0.0);
        for (const CoverageDiff& d : t.names)
            EXPECT_EQ(d.verdict, DiffVerdict::Pass) << d.name << ": max_abs " << d.max_abs;
    }
}

INSTANTIATE_TEST_SUITE_P(Scenes, RendererImageDiff, testing::ValuesIn(kCases),
                         [](const testing::TestParamInfo<RenderCase>& info) {
                             return std::string(info.param.name);
                         });

// `--regenerate-references` rewrites renderer/tests/ref/ from the cases that own a reference
// (a variant compares to another case's) and runs no test; anything else runs the tests.
int main(int argc, char** argv) {
    if (argc == 2 && std::string(argv[1]) == "--regenerate-references") {
        TempDir dir;
        fs::create_directories(kReferences);
        for (const RenderCase& c : kCases) {
            if (std::string(c.name) != fs::path(c.reference).stem()) continue;
            const CommandResult r = run_case(c, dir / c.reference);
            if (r.exit_code != 0) {
                std::cerr << c.name << ": " << r.err;
                return 1;
            }
            fs::copy_file(dir / c.reference, kReferences / c.reference, fs::copy_options::overwrite_existing);
            std::cout << "regenerated " << (kReferences / c.reference).string() << "\n";
        }
        return 0;
    }
    testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
