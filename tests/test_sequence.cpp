#include <cryptomatte/error.h>
#include <cryptomatte/sequence.h>

#include "support/synthetic_exr.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

using namespace cryptomatte;
namespace fs = std::filesystem;
using cryptomatte::test::TempDir;

namespace {

template <typename F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "no error";
}

std::string pattern_error(std::string_view text) {
    return error_of([&] { SequencePattern::parse(text); });
}

std::string range_error(std::string_view text) {
    return error_of([&] { FrameRange::parse(text); });
}

std::vector<int> frames_of(std::string_view text) { return FrameRange::parse(text).frames(); }

void touch(const fs::path& path) { std::ofstream(path) << "x"; }

}  // namespace

// ---------------------------------------------------------------------------------------
// Patterns

TEST(SequencePattern, HashesAreDigitsOfPadding) {
    const SequencePattern p = SequencePattern::parse("render/shot.####.exr");
    EXPECT_TRUE(p.is_sequence());
    EXPECT_EQ(p.prefix(), "render/shot.");
    EXPECT_EQ(p.suffix(), ".exr");
    EXPECT_EQ(p.padding(), 4);
    EXPECT_EQ(p.text(), "render/shot.####.exr");
    EXPECT_EQ(p.folder(), fs::path("render"));
    EXPECT_EQ(p.path_for(1001), fs::path("render/shot.1001.exr"));
    EXPECT_EQ(p.path_for(7), fs::path("render/shot.0007.exr"));
    EXPECT_EQ(p.path_for(12345), fs::path("render/shot.12345.exr"));  // wider, never cut

    const SequencePattern one = SequencePattern::parse("shot.#.exr");
    EXPECT_EQ(one.padding(), 1);
    EXPECT_EQ(one.path_for(7), fs::path("shot.7.exr"));
    EXPECT_EQ(one.path_for(1001), fs::path("shot.1001.exr"));
    EXPECT_EQ(one.folder(), fs::path(""));
}

TEST(SequencePattern, PrintfTokens) {
    const SequencePattern p = SequencePattern::parse("shot_%04d.exr");
    EXPECT_EQ(p.prefix(), "shot_");
    EXPECT_EQ(p.suffix(), ".exr");
    EXPECT_EQ(p.padding(), 4);
    EXPECT_EQ(p.path_for(42), fs::path("shot_0042.exr"));

    const SequencePattern d = SequencePattern::parse("shot.%d.exr");
    EXPECT_EQ(d.padding(), 1);
    EXPECT_EQ(d.path_for(42), fs::path("shot.42.exr"));
    EXPECT_EQ(SequencePattern::parse("a.%0d.exr").path_for(5), fs::path("a.5.exr"));
    EXPECT_EQ(SequencePattern::parse("a.%010d.exr").path_for(5), fs::path("a.0000000005.exr"));
}

TEST(SequencePattern, NegativeFramesCountTheSignInTheWidth) {
    const SequencePattern p = SequencePattern::parse("shot.####.exr");
    EXPECT_EQ(p.path_for(-1), fs::path("shot.-001.exr"));
    EXPECT_EQ(p.path_for(-1234), fs::path("shot.-1234.exr"));
    EXPECT_EQ(p.path_for(0), fs::path("shot.0000.exr"));
    EXPECT_EQ(SequencePattern::parse("shot.%d.exr").path_for(-5), fs::path("shot.-5.exr"));
}

TEST(SequencePattern, LiteralPercentAndAt) {
    const SequencePattern p = SequencePattern::parse("100%%_@2x.####.exr");
    EXPECT_EQ(p.prefix(), "100%_@2x.");
    EXPECT_EQ(p.path_for(3), fs::path("100%_@2x.0003.exr"));
    const SequencePattern plain = SequencePattern::parse("a/b/100%%.exr");
    EXPECT_FALSE(plain.is_sequence());
    EXPECT_EQ(plain.padding(), 0);
    EXPECT_EQ(plain.prefix(), "a/b/100%.exr");
    EXPECT_EQ(plain.path_for(1001), fs::path("a/b/100%.exr"));
}

TEST(SequencePattern, TokenAtStartOrEndOfName) {
    const SequencePattern start = SequencePattern::parse("render/####.exr");
    EXPECT_EQ(start.prefix(), "render/");
    EXPECT_EQ(start.path_for(12), fs::path("render/0012.exr"));
    EXPECT_EQ(start.match("0012.exr"), 12);
    const SequencePattern end = SequencePattern::parse("shot_###");
    EXPECT_EQ(end.suffix(), "");
    EXPECT_EQ(end.path_for(5), fs::path("shot_005"));
}

TEST(SequencePattern, Errors) {
    EXPECT_EQ(pattern_error("a.####.##.exr"),
              "sequence pattern: more than one frame token in \"a.####.##.exr\" at column 8");
    EXPECT_EQ(pattern_error("a.%04d.####.exr"),
              "sequence pattern: more than one frame token in \"a.%04d.####.exr\" at column 8");
    EXPECT_EQ(pattern_error("a.%q.exr"),
              "sequence pattern: unsupported token \"%q\" (use %d or %04d; %% for a literal %) "
              "in \"a.%q.exr\" at column 3");
    EXPECT_EQ(pattern_error("a.%04s.exr"),
              "sequence pattern: unsupported token \"%04s\" (use %d or %04d; %% for a literal %) "
              "in \"a.%04s.exr\" at column 3");
    EXPECT_EQ(pattern_error("a.%4d.exr"),
              "sequence pattern: space padding \"%4d\" is not supported (use %04d) in "
              "\"a.%4d.exr\" at column 3");
    EXPECT_EQ(pattern_error("a.exr%"),
              "sequence pattern: unfinished % token (use %% for a literal %) in \"a.exr%\" at "
              "column 6");
    EXPECT_EQ(pattern_error("shots/####/a.exr"),
              "sequence pattern: the frame token must be in the file name, not the folder in "
              "\"shots/####/a.exr\" at column 7");
    EXPECT_EQ(pattern_error("a.###########.exr"),
              "sequence pattern: padding of 11 digits is more than 10 in \"a.###########.exr\" "
              "at column 3");
    EXPECT_EQ(pattern_error("a.%011d.exr"),
              "sequence pattern: padding of 11 digits is more than 10 in \"a.%011d.exr\" at "
              "column 3");
    EXPECT_EQ(pattern_error("a.%099999999999d.exr"),
              "sequence pattern: padding of 99999999999 digits is more than 10 in "
              "\"a.%099999999999d.exr\" at column 3");
}

TEST(SequencePattern, MatchTakesOnlyTheSpellingPathForWrites) {
    const SequencePattern p = SequencePattern::parse("render/shot.####.exr");
    EXPECT_EQ(p.match("shot.1001.exr"), 1001);
    EXPECT_EQ(p.match("shot.0007.exr"), 7);
    EXPECT_EQ(p.match("shot.12345.exr"), 12345);
    EXPECT_EQ(p.match("shot.-001.exr"), -1);
    EXPECT_EQ(p.match("shot.01002.exr"), std::nullopt);  // wrong padding
    EXPECT_EQ(p.match("shot.007.exr"), std::nullopt);
    EXPECT_EQ(p.match("shot.1001.exr.tmp"), std::nullopt);
    EXPECT_EQ(p.match("other.1001.exr"), std::nullopt);
    EXPECT_EQ(p.match("shot.+001.exr"), std::nullopt);
    EXPECT_EQ(p.match("shot.10a1.exr"), std::nullopt);
    EXPECT_EQ(p.match("shot..exr"), std::nullopt);
    EXPECT_EQ(p.match("shot.99999999999.exr"), std::nullopt);  // beyond int
    const SequencePattern unpadded = SequencePattern::parse("shot.#.exr");
    EXPECT_EQ(unpadded.match("shot.7.exr"), 7);
    EXPECT_EQ(unpadded.match("shot.07.exr"), std::nullopt);
    EXPECT_EQ(unpadded.match("shot.-0.exr"), std::nullopt);
    EXPECT_EQ(SequencePattern::parse("shot.exr").match("shot.exr"), std::nullopt);
}

TEST(SequencePattern, ForInputTakesAnExistingFileLiterally) {
    TempDir dir;
    const fs::path odd = dir / "take#2.exr";
    touch(odd);
    const SequencePattern existing = SequencePattern::for_input(odd.string());
    EXPECT_FALSE(existing.is_sequence());
    EXPECT_EQ(existing.path_for(1), odd);
    const SequencePattern missing = SequencePattern::for_input((dir / "take#3.exr").string());
    EXPECT_TRUE(missing.is_sequence());
    EXPECT_EQ(missing.padding(), 1);
}

// ---------------------------------------------------------------------------------------
// Frame ranges

TEST(FrameRange, SingleRangeStepAndLists) {
    EXPECT_EQ(frames_of("1001"), std::vector<int>({1001}));
    EXPECT_EQ(frames_of("1001-1005"), std::vector<int>({1001, 1002, 1003, 1004, 1005}));
    EXPECT_EQ(frames_of("1001-1010x3"), std::vector<int>({1001, 1004, 1007, 1010}));
    EXPECT_EQ(frames_of("1001-1009x3"), std::vector<int>({1001, 1004, 1007}));  // last not hit
    EXPECT_EQ(frames_of("1,5,10-20x5"), std::vector<int>({1, 5, 10, 15, 20}));
    EXPECT_EQ(frames_of(" 3 , 1 "), std::vector<int>({1, 3}));
    EXPECT_EQ(frames_of("5-5"), std::vector<int>({5}));
    EXPECT_EQ(FrameRange::parse("1001-1100").size(), 100u);
}

TEST(FrameRange, OrderedAndDeduplicated) {
    EXPECT_EQ(frames_of("10-12,1-3,11,2"), std::vector<int>({1, 2, 3, 10, 11, 12}));
    EXPECT_EQ(frames_of("1-10x2,1-10x3"), std::vector<int>({1, 3, 4, 5, 7, 9, 10}));
}

TEST(FrameRange, NegativeFrames) {
    EXPECT_EQ(frames_of("-3--1"), std::vector<int>({-3, -2, -1}));
    EXPECT_EQ(frames_of("-2-2x2"), std::vector<int>({-2, 0, 2}));
    EXPECT_EQ(frames_of("-5"), std::vector<int>({-5}));
}

TEST(FrameRange, Errors) {
    EXPECT_EQ(range_error("1-10x0"),
              "frame range: step must be positive in \"1-10x0\" at column 6");
    EXPECT_EQ(range_error("1,5,10-20x0"),
              "frame range: step must be positive in \"10-20x0\" at column 11");
    EXPECT_EQ(range_error("1,5,10-20x-1"),
              "frame range: step must be positive in \"10-20x-1\" at column 11");
    EXPECT_EQ(range_error("1-10x-2"),
              "frame range: step must be positive in \"1-10x-2\" at column 6");
    EXPECT_EQ(range_error("1-10x"), "frame range: expected a step in \"1-10x\" at column 6");
    EXPECT_EQ(range_error("5x2"),
              "frame range: a step needs a range (first-last) in \"5x2\" at column 2");
    EXPECT_EQ(range_error("1100-1001"),
              "frame range: the range ends before it starts in \"1100-1001\" at column 1");
    EXPECT_EQ(range_error("1,,2"), "frame range: empty item in \"1,,2\" at column 3");
    EXPECT_EQ(range_error("1,"), "frame range: empty item in \"1,\" at column 3");
    EXPECT_EQ(range_error(""), "frame range: no frames given");
    EXPECT_EQ(range_error("  "), "frame range: no frames given");
    EXPECT_EQ(range_error("abc"),
              "frame range: expected a frame number but found \"a\" in \"abc\" at column 1");
    EXPECT_EQ(range_error("1-"), "frame range: expected the last frame in \"1-\" at column 3");
    EXPECT_EQ(range_error("1-10y"), "frame range: unexpected \"y\" in \"1-10y\" at column 5");
    EXPECT_EQ(range_error("1 - 10"), "frame range: unexpected \" \" in \"1 - 10\" at column 2");
    EXPECT_EQ(range_error("99999999999"),
              "frame range: 99999999999 is out of range in \"99999999999\" at column 1");
}

TEST(FrameRange, CapRefusesAbsurdInputBeforeAllocating) {
    EXPECT_EQ(FrameRange::parse("1-1000000").size(), 1'000'000u);
    EXPECT_EQ(range_error("0-1000000"),
              "frame range: more than 1000000 frames in \"0-1000000\" at column 1");
    EXPECT_EQ(range_error("-2147483648-2147483647"),
              "frame range: more than 1000000 frames in \"-2147483648-2147483647\" at column 1");
    // Counted per item, before de-duplication.
    EXPECT_EQ(range_error("1-600000, 1-600000"),
              "frame range: more than 1000000 frames in \"1-600000\" at column 11");
    // A big step keeps a wide range small.
    EXPECT_EQ(frames_of("-2147483648-2147483647x2147483647"),
              std::vector<int>({-2147483648, -1, 2147483646}));
}

TEST(FrameRange, FormatAndOf) {
    EXPECT_EQ(FrameRange::parse("1001-1005,1007,1010-1012").format(), "1001-1005,1007,1010-1012");
    EXPECT_EQ(FrameRange::parse("1-9x2").format(), "1,3,5,7,9");
    EXPECT_EQ(FrameRange::of({5, 3, 4, 3, -1}).format(), "-1,3-5");
    EXPECT_EQ(FrameRange::of({}).format(), "");
    EXPECT_TRUE(FrameRange::of({}).empty());
}

// ---------------------------------------------------------------------------------------
// Discovery

TEST(DiscoverFrames, FindsExactlyTheFramesOfThePattern) {
    TempDir dir;
    for (int f = 1001; f <= 1005; ++f) touch(dir / ("name." + std::to_string(f) + ".exr"));
    touch(dir / "name.1001.exr.tmp");  // a writer's leftover
    touch(dir / "name.01002.exr");     // wrong padding: another sequence
    touch(dir / "other.1001.exr");
    touch(dir / "name.1006.EXR");      // case matters
    touch(dir / ".name.tmp123-0.exr");
    touch(dir / "name.exr");
    const SequencePattern p = SequencePattern::parse((dir / "name.####.exr").string());
    EXPECT_EQ(discover_frames(p).frames(), std::vector<int>({1001, 1002, 1003, 1004, 1005}));

    // Unpadded: the 5-digit name is frame 1002 only for a 5-digit pattern.
    EXPECT_EQ(discover_frames(SequencePattern::parse((dir / "name.#####.exr").string())).frames(),
              std::vector<int>({1002}));
    // %d is unpadded too, and 1001..1005 are spelled without padding.
    EXPECT_EQ(discover_frames(SequencePattern::parse((dir / "name.%d.exr").string())).frames(),
              std::vector<int>({1001, 1002, 1003, 1004, 1005}));
}

TEST(DiscoverFrames, GapsNegativeAndDirectories) {
    TempDir dir;
    for (int f : {-2, 0, 7, 10})
        touch(SequencePattern::parse((dir / "s_####.exr").string()).path_for(f));
    fs::create_directory(dir / "s_0011.exr");  // named like a frame: kept, to fail loudly
    const SequencePattern p = SequencePattern::parse((dir / "s_####.exr").string());
    EXPECT_EQ(discover_frames(p).frames(), std::vector<int>({-2, 0, 7, 10, 11}));
}

TEST(DiscoverFrames, Errors) {
    TempDir dir;
    touch(dir / "name.1001.exr.tmp");
    const std::string text = (dir / "name.####.exr").string();
    EXPECT_EQ(error_of([&] { discover_frames(SequencePattern::parse(text)); }),
              text + ": no frames found: no file in " + dir.path().string() +
                  " is named like name.1001.exr");
    const std::string missing = (dir / "nope" / "name.####.exr").string();
    EXPECT_EQ(error_of([&] { discover_frames(SequencePattern::parse(missing)); }),
              missing + ": cannot list the folder " + (dir / "nope").string() +
                  ": No such file or directory");
    EXPECT_EQ(error_of([&] { discover_frames(SequencePattern::parse("name.exr")); }),
              "name.exr: not a sequence pattern (no #### or %04d frame token)");
}

// ---------------------------------------------------------------------------------------
// Inputs and outputs

TEST(SequenceFrames, GivenRangeDiscoveredOrSingleFile) {
    TempDir dir;
    for (int f : {1, 2, 4}) touch(dir / ("a." + std::to_string(f) + ".exr"));
    const SequencePattern p = SequencePattern::parse((dir / "a.#.exr").string());

    const std::vector<SequenceFrame> found = sequence_frames(p);
    ASSERT_EQ(found.size(), 3u);
    EXPECT_EQ(found[2], (SequenceFrame{4, dir / "a.4.exr"}));

    // Given frames are kept even when missing: they fail when read, like any bad frame.
    const std::vector<SequenceFrame> given = sequence_frames(p, FrameRange::parse("2-3"));
    EXPECT_EQ(given, (std::vector<SequenceFrame>{{2, dir / "a.2.exr"}, {3, dir / "a.3.exr"}}));

    const SequencePattern single = SequencePattern::parse("shot.exr");
    EXPECT_EQ(sequence_frames(single),
              (std::vector<SequenceFrame>{{std::nullopt, fs::path("shot.exr")}}));
    EXPECT_EQ(error_of([&] { sequence_frames(single, FrameRange::parse("1")); }),
              "shot.exr: a frame range was given but the path has no #### or %04d frame token");
}

TEST(OutputPaths, MapsEachFrame) {
    const std::vector<SequenceFrame> inputs = {{1001, "in/a.1001.exr"}, {1002, "in/a.1002.exr"}};
    EXPECT_EQ(output_paths(SequencePattern::parse("out/m_%06d.png"), inputs),
              (std::vector<fs::path>{"out/m_001001.png", "out/m_001002.png"}));
    // One frame of a sequence may go to one plain file.
    EXPECT_EQ(output_paths(SequencePattern::parse("out/m.exr"), {inputs[0]}),
              (std::vector<fs::path>{"out/m.exr"}));
    EXPECT_EQ(output_paths(SequencePattern::parse("out/m.exr"), {{std::nullopt, "in/a.exr"}}),
              (std::vector<fs::path>{"out/m.exr"}));
    EXPECT_TRUE(output_paths(SequencePattern::parse("out/m.exr"), {}).empty());
}

TEST(OutputPaths, Refusals) {
    const std::vector<SequenceFrame> inputs = {
        {1, "in/a.1.exr"}, {2, "in/a.2.exr"}, {10, "in/a.10.exr"}};
    EXPECT_EQ(error_of([&] { output_paths(SequencePattern::parse("out/m.exr"), inputs); }),
              "out/m.exr: the output has no #### or %04d frame token, but there are 3 frames to "
              "write");
    EXPECT_EQ(error_of([&] {
                  output_paths(SequencePattern::parse("out/m.####.exr"), {{std::nullopt, "a.exr"}});
              }),
              "out/m.####.exr: the output has a frame token but the input is a single file");
    // The same files spelled another way.
    EXPECT_EQ(error_of([&] { output_paths(SequencePattern::parse("in/../in/a.%d.exr"), inputs); }),
              "in/../in/a.1.exr: the output of frame 1 would overwrite the input of frame 1; "
              "choose another path");
    // Another frame's input: frames run in parallel, so this would destroy frame 10.
    EXPECT_EQ(error_of([&] { output_paths(SequencePattern::parse("in/a.#0.exr"), inputs); }),
              "in/a.10.exr: the output of frame 1 would overwrite the input of frame 10; choose "
              "another path");
    EXPECT_EQ(error_of([&] {
                  output_paths(SequencePattern::parse("./a.exr"), {{std::nullopt, "a.exr"}});
              }),
              "./a.exr: the output would overwrite the input; choose another path");
}

TEST(OutputPaths, ResolvesLinks) {
    TempDir dir;
    fs::create_directory(dir / "real");
    fs::create_directory_symlink(dir / "real", dir / "link");
    touch(dir / "real" / "a.1.exr");
    const std::vector<SequenceFrame> inputs = {{1, dir / "real" / "a.1.exr"}};
    const SequencePattern out = SequencePattern::parse((dir / "link" / "a.#.exr").string());
    EXPECT_EQ(error_of([&] { output_paths(out, inputs); }),
              (dir / "link" / "a.1.exr").string() +
                  ": the output of frame 1 would overwrite the input of frame 1; choose another "
                  "path");
}

TEST(Sequence, MissingFramesAtTheSequencesOwnStep) {
    EXPECT_EQ(missing_frames(FrameRange::parse("1001-1003,1005-1049,1052-1100")), (std::vector<int>{1004, 1050, 1051}));
    EXPECT_EQ(missing_frames(FrameRange::parse("1001,1004")), (std::vector<int>{1002, 1003}));
    // On twos: the step shows twice, so nothing is missing; a hole in it is.
    EXPECT_TRUE(missing_frames(FrameRange::parse("1001-1009x2")).empty());
    EXPECT_EQ(missing_frames(FrameRange::parse("1001,1003,1005,1009")), (std::vector<int>{1007}));
    EXPECT_TRUE(missing_frames(FrameRange::parse("1001")).empty());
    EXPECT_EQ(describe_missing_frames(FrameRange::parse("1001,1004"), {1002, 1003}),
              "2 frames missing in 1001-1004: 1002-1003");
}
