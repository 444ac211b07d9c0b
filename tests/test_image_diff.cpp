// Image-diff tests in the style of OpenImageIO's testsuite: run `cryptomatte extract`,
// compare its output with a reference in tests/ref/ under an explicit tolerance.
//
// A case fails when more than `fail_percent` of the pixels differ by more than
// `fail_threshold`, or when any pixel differs by more than `hard_fail`, or when the
// size or channels differ. References are rewritten only on purpose, by
// `test_image_diff --regenerate-references` (scripts/regenerate-references): a mode of its
// own that runs no test, so a test run can never pass by overwriting what it compares to.
#include "support/fixtures.h"
#include "support/run_command.h"
#include "support/synthetic_exr.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

const fs::path kReferences = fs::path(CRYPTOMATTE_SOURCE_DIR) / "tests/ref";

struct DiffCase {
    const char* name;       // also the reference file name
    const char* sample;     // in samples/psyop
    std::vector<std::string> args;  // after "extract SAMPLE"
    double fail_threshold;
    double fail_percent;
    double hard_fail;
};

// Float EXR mattes must match to float rounding; 16-bit PNGs to one code value.
const DiffCase kCases[] = {
    {"cornell_rect.exr", "cornellBox_CryptoWildcard.0001.exr", {"-s", "*Rect*"}, 1e-6, 0, 1e-5},
    {"cornell_asterisk.png", "cornellBox_CryptoWildcard.0001.exr", {"-s", R"("has_\*_asterisk")"},
     1.0 / 65535, 0, 2.0 / 65535},
    {"cornell_exclusion.exr", "cornellBox_CryptoWildcard.0001.exr",
     {"-s", "*asterisk, -has_n*, sphere_*", "--clamp"}, 1e-6, 0, 1e-5},
    {"special_chars_all.exr", "special_chars.exr", {"-s", "*"}, 1e-6, 0, 1e-5},
    {"sidecar_default.exr", "sidecar_manifest.exr", {"-s", "default"}, 1e-6, 0, 1e-5},
    {"multichannel_material.tif", "multichannel.exr", {"--layer", "crypto_material", "-s", "*"},
     1e-6, 0, 1e-5},
};

class ImageDiff : public testing::TestWithParam<DiffCase> {};

// Runs the case's extract into `output`; the exit code and stderr.
CommandResult run_case(const DiffCase& c, const fs::path& output) {
    std::vector<std::string> args = {"extract", (kSamples / c.sample).string()};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.insert(args.end(), {"-o", output.string()});
    return run_command(CRYPTOMATTE_CLI, args);
}

}  // namespace

TEST_P(ImageDiff, MatchesReference) {
    const DiffCase& c = GetParam();
    TempDir dir;
    const fs::path output = dir / c.name;
    const CommandResult r = run_case(c, output);
    ASSERT_EQ(r.exit_code, 0) << r.err;

    const fs::path reference = kReferences / c.name;
    ASSERT_TRUE(fs::exists(reference)) << "missing reference " << reference
                                       << "; write it on purpose with scripts/regenerate-references";

    OIIO::ImageBuf actual(output.string());
    OIIO::ImageBuf expected(reference.string());
    ASSERT_TRUE(actual.read()) << actual.geterror();
    ASSERT_TRUE(expected.read()) << expected.geterror();
    ASSERT_EQ(actual.spec().full_width, expected.spec().full_width);
    ASSERT_EQ(actual.spec().full_height, expected.spec().full_height);
    ASSERT_EQ(actual.spec().width, expected.spec().width);
    ASSERT_EQ(actual.spec().height, expected.spec().height);
    ASSERT_EQ(actual.spec().channelnames, expected.spec().channelnames);
    const auto result = OIIO::ImageBufAlgo::compare(actual, expected, static_cast<float>(c.fail_threshold),
                                                    static_cast<float>(c.fail_threshold));
    const double pixels = static_cast<double>(actual.spec().image_pixels());
    EXPECT_LE(100.0 * static_cast<double>(result.nfail) / pixels, c.fail_percent)
        << result.nfail << " pixels differ by more than " << c.fail_threshold;
    EXPECT_LE(result.maxerror, c.hard_fail)
        << "worst pixel (" << result.maxx << ", " << result.maxy << ")";
}

INSTANTIATE_TEST_SUITE_P(Extract, ImageDiff, testing::ValuesIn(kCases),
                         [](const testing::TestParamInfo<DiffCase>& info) {
                             std::string name = info.param.name;
                             for (char& ch : name)
                                 if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                             return name;
                         });

// The comparison itself must be able to fail: a matte compared with a different one.
TEST(ImageDiffSelfCheck, DifferentMattesDiffer) {
    OIIO::ImageBuf a((kReferences / "cornell_rect.exr").string());
    OIIO::ImageBuf b((kReferences / "cornell_exclusion.exr").string());
    ASSERT_TRUE(a.read() && b.read());
    const auto result = OIIO::ImageBufAlgo::compare(a, b, 1e-6f, 1e-6f);
    EXPECT_GT(result.nfail, 1000u);
    EXPECT_GT(result.maxerror, 0.5);
}

// `--regenerate-references` rewrites tests/ref/ and runs no test; anything else runs the tests.
int main(int argc, char** argv) {
    if (argc == 2 && std::string(argv[1]) == "--regenerate-references") {
        TempDir dir;
        for (const DiffCase& c : kCases) {
            const CommandResult r = run_case(c, dir / c.name);
            if (r.exit_code != 0) {
                std::cerr << c.name << ": " << r.err;
                return 1;
            }
            fs::copy_file(dir / c.name, kReferences / c.name, fs::copy_options::overwrite_existing);
            std::cout << "regenerated " << (kReferences / c.name).string() << "\n";
        }
        return 0;
    }
    testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
