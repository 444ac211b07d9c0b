// The semantic diff (diff.h, `cryptomatte diff`): files that store the same mattes differently
// are equal, and a real change is found, named and measured exactly.
#include "support/fixtures.h"
#include "support/run_command.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/diff.h>
#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/rank_image.h>
#include <cryptomatte/writer.h>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <limits>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

const fs::path kMultichannel = kMulti;
constexpr const char* kType = "uCryptoWildcard";
// A name with coverage in a block of rows of the cornell box (display coordinates).
constexpr const char* kName = "Rect_[]_right";
const Box kBlock{700, 100, 740, 180};

struct Source {
    std::string name;
    RankImage ranks;
    Manifest manifest;
};

Source load(const fs::path& path, const std::string& type_name) {
    const CryptomatteFile file = CryptomatteFile::open(path);
    const CryptomatteType& type = file.type(type_name);
    return {type.name(), read_ranks(file, type, type.data_window), *type.manifest};
}

void write(const fs::path& path, const std::vector<Source>& sources, CryptomatteWriteOptions options = {}) {
    std::vector<LoadedType> types;
    for (const Source& s : sources) types.push_back(make_loaded_type(s.name, s.ranks, s.manifest));
    write_cryptomatte_exr(path, types, nullptr, options);
}

DiffReport compare(const fs::path& a, const fs::path& b, const DiffOptions& options = {}) {
    return diff(CryptomatteFile::open(a), CryptomatteFile::open(b), options);
}

const CoverageDiff& named(const TypeDiff& t, const std::string& name) {
    const auto it = std::find_if(t.names.begin(), t.names.end(), [&](const CoverageDiff& d) { return d.name == name; });
    if (it == t.names.end()) throw std::runtime_error("no compared name " + name);
    return *it;
}

bool has_structure(const TypeDiff& t, const std::string& what, const std::string& a, const std::string& b) {
    return std::any_of(t.structure.begin(), t.structure.end(),
                       [&](const StructureDifference& s) { return s.what == what && s.a == a && s.b == b; });
}

// The matte of `id` at (x, y): the sum over the ranks, as compute_matte sums it.
float matte_at(const RankImage& r, Id id, int x, int y) {
    float sum = 0.0f;
    for (std::size_t k = 0; k < r.rank_count(); ++k)
        if (r.id_at(x, y, k) == id) sum += r.coverage_at(x, y, k);
    return sum;
}

// Every sample of `id`, in every pixel and rank, times `factor`.
void scale_coverage(RankImage& ranks, Id id, float factor) {
    for (std::size_t r = 0; r < ranks.rank_count(); ++r)
        for (std::size_t i = 0; i < ranks.plane_size(); ++i)
            if (id_from_float(ranks.ids(r)[i]) == id) ranks.coverages(r)[i] *= factor;
}

// The cornell box with every sample of kName gone (ID kept, coverage 0), written to `path`.
void write_without_name(const fs::path& path) {
    Source s = load(kCornell, kType);
    scale_coverage(s.ranks, *s.manifest.find(kName), 0.0f);
    write(path, {s});
}

void expect_equal_everywhere(const DiffReport& report) {
    EXPECT_EQ(report.verdict, DiffVerdict::Pass);
    for (const TypeDiff& t : report.types) {
        SCOPED_TRACE(t.type);
        EXPECT_EQ(t.verdict, DiffVerdict::Pass);
        EXPECT_EQ(t.differing_names(), 0u);
        EXPECT_EQ(t.totals.max_abs, 0.0);
        EXPECT_GT(t.totals.sum_a, 100.0);
        EXPECT_EQ(t.totals.sum_a, t.totals.sum_b);
        for (const CoverageDiff& d : t.names) EXPECT_EQ(d.max_abs, 0.0) << d.name;
    }
}

}  // namespace

TEST(Diff, AFileEqualsItself) {
    const DiffReport r = compare(kCornell, kCornell);
    expect_equal_everywhere(r);
    ASSERT_EQ(r.types.size(), 1u);
    const TypeDiff& t = r.types[0];
    EXPECT_EQ(t.type, kType);
    EXPECT_EQ(t.pixels, 960u * 540u);
    EXPECT_EQ(t.names.size(), 7u);  // every manifest name, sorted
    EXPECT_EQ(t.names.front().name, "Rect_[]_right");
    EXPECT_TRUE(t.structure.empty());
    EXPECT_TRUE(t.only_in_a.empty() && t.only_in_b.empty() && t.manifest_differences.empty());
    // The coverage sums are the mattes' sums (docs/conformance.md).
    EXPECT_NEAR(named(t, "Rect_[]_right").sum_a, 51411.4461, 1e-3);
    EXPECT_NEAR(named(t, "has_n_asterisk").sum_b, 105228.7475, 1e-3);
}

TEST(Diff, AByteDifferentPixelIdenticalCopyIsEqual) {
    TempDir dir;
    CryptomatteWriteOptions piz;
    piz.compression = "piz";
    write(dir / "copy.exr", {load(kCornell, kType)}, piz);
    const DiffReport r = compare(kCornell, dir / "copy.exr");
    expect_equal_everywhere(r);
    EXPECT_TRUE(has_structure(r.types[0], "compression", "zips", "piz"));
}

TEST(Diff, RotatedRankLayersAreEqual) {
    TempDir dir;
    Source s = load(kCornell, kType);
    Source rotated = s;
    // Layer k moves to layer k + 1: ranks 0,1 -> 2,3 -> 4,5 -> 0,1.
    for (std::size_t r = 0; r < 6; ++r) {
        std::copy_n(s.ranks.ids(r), s.ranks.plane_size(), rotated.ranks.ids((r + 2) % 6));
        std::copy_n(s.ranks.coverages(r), s.ranks.plane_size(), rotated.ranks.coverages((r + 2) % 6));
    }
    write(dir / "rotated.exr", {rotated});
    const DiffReport r = compare(kCornell, dir / "rotated.exr");
    expect_equal_everywhere(r);
    // Reported, never a failure: the rotated ranks are out of coverage order.
    const auto unsorted = std::find_if(r.types[0].structure.begin(), r.types[0].structure.end(),
                                       [](const StructureDifference& d) { return d.what == "unsorted ranks"; });
    ASSERT_NE(unsorted, r.types[0].structure.end());
    EXPECT_EQ(unsorted->a, "2672 pixels");  // V-Ray's own file has some
    EXPECT_EQ(unsorted->b, "338024 pixels");
}

TEST(Diff, EightRanksInsteadOfSixAreEqual) {
    TempDir dir;
    const Source s = load(kCornell, kType);
    Source eight{s.name, RankImage(s.ranks.window(), s.ranks.display_window(), 8), s.manifest};
    std::copy(s.ranks.planes().begin(), s.ranks.planes().end(), eight.ranks.planes().begin());
    write(dir / "eight.exr", {eight});
    const DiffReport r = compare(kCornell, dir / "eight.exr");
    expect_equal_everywhere(r);
    EXPECT_TRUE(has_structure(r.types[0], "ranks", "6", "8"));
}

TEST(Diff, OnePartPerTypeAndOtherSuffixesAreEqual) {
    TempDir dir;
    std::vector<Source> sources;
    for (const char* type : {"crypto_asset", "crypto_material", "crypto_object"}) sources.push_back(load(kMultichannel, type));
    CryptomatteWriteOptions split;
    split.multi_part = true;
    split.suffixes = ChannelSuffixes::Words;
    write(dir / "parts.exr", sources, split);
    const DiffReport r = compare(kMultichannel, dir / "parts.exr");
    ASSERT_EQ(r.types.size(), 3u);
    expect_equal_everywhere(r);
    const TypeDiff& object = r.types[2];
    EXPECT_EQ(object.type, "crypto_object");
    EXPECT_EQ(object.names.size(), 407u);
    EXPECT_TRUE(has_structure(object, "parts", "1 part, ranks in part 0", "3 parts, ranks in part 2"))
        << to_json(r);
    EXPECT_TRUE(has_structure(object, "channel suffixes", "R/G/B/A", "red/green/blue/alpha"));
}

TEST(Diff, ANameLosingCoverageInABlockFailsAloneWithItsExactMaximum) {
    TempDir dir;
    Source s = load(kCornell, kType);
    const Id id = *s.manifest.find(kName);
    float expected = 0.0f;
    for (int y = kBlock.ymin; y <= kBlock.ymax; ++y)
        for (int x = kBlock.xmin; x <= kBlock.xmax; ++x) {
            expected = std::max(expected, matte_at(s.ranks, id, x, y));
            for (std::size_t r = 0; r < 6; ++r)
                if (s.ranks.id_at(x, y, r) == id) s.ranks.coverages(r)[s.ranks.index(x, y)] = 0.0f;
        }
    ASSERT_GT(expected, 0.5f);
    write(dir / "lost.exr", {s});
    const DiffReport r = compare(kCornell, dir / "lost.exr");
    EXPECT_EQ(r.verdict, DiffVerdict::Fail);
    const TypeDiff& t = r.types[0];
    EXPECT_EQ(t.differing_names(), 1u);
    const CoverageDiff& lost = named(t, kName);
    EXPECT_EQ(lost.verdict, DiffVerdict::Fail);
    EXPECT_EQ(lost.max_abs, static_cast<double>(expected));
    ASSERT_TRUE(lost.worst_pixel);
    EXPECT_TRUE(kBlock.contains(lost.worst_pixel->first, lost.worst_pixel->second));
    EXPECT_GT(lost.sum_a, lost.sum_b);
    EXPECT_GT(lost.pixels_over_fail, 100u);
    EXPECT_DOUBLE_EQ(lost.percent_over_fail, 100.0 * double(lost.pixels_over_fail) / (960.0 * 540.0));
    for (const CoverageDiff& d : t.names)
        if (d.name != kName) EXPECT_EQ(d.max_abs, 0.0) << d.name;
    // The coverage went to the background: the totals fail too.
    EXPECT_EQ(t.totals.verdict, DiffVerdict::Fail);
    EXPECT_EQ(t.totals.max_abs, lost.max_abs);
}

TEST(Diff, ARegionComparesOnlyItsPixels) {
    TempDir dir;
    Source s = load(kCornell, kType);
    const Id id = *s.manifest.find(kName);
    for (int y = kBlock.ymin; y <= kBlock.ymax; ++y)
        for (int x = kBlock.xmin; x <= kBlock.xmax; ++x)
            for (std::size_t r = 0; r < 6; ++r)
                if (s.ranks.id_at(x, y, r) == id) s.ranks.coverages(r)[s.ranks.index(x, y)] = 0.0f;
    write(dir / "lost.exr", {s});
    // Beside the changed block: nothing differs, and only the region's pixels are counted.
    DiffOptions beside;
    beside.region = Box{0, 0, kBlock.xmin - 1, 539};
    const DiffReport clean = compare(kCornell, dir / "lost.exr", beside);
    EXPECT_EQ(clean.verdict, DiffVerdict::Pass);
    EXPECT_EQ(clean.types[0].region, (Box{0, 0, kBlock.xmin - 1, 539}));
    EXPECT_EQ(clean.types[0].pixels, static_cast<std::size_t>(kBlock.xmin) * 540u);
    // Over the block: the same failure as the whole frame's.
    DiffOptions over;
    over.region = kBlock;
    const DiffReport r = compare(kCornell, dir / "lost.exr", over);
    const DiffReport whole = compare(kCornell, dir / "lost.exr");
    EXPECT_EQ(r.verdict, DiffVerdict::Fail);
    EXPECT_EQ(named(r.types[0], kName).max_abs, named(whole.types[0], kName).max_abs);
    EXPECT_EQ(named(r.types[0], kName).pixels_over_fail, named(whole.types[0], kName).pixels_over_fail);
    EXPECT_EQ(r.types[0].pixels, static_cast<std::size_t>(kBlock.width()) * static_cast<std::size_t>(kBlock.height()));
    // Outside both display windows: nothing to compare, nothing differs.
    DiffOptions outside;
    outside.region = Box{2000, 2000, 2010, 2010};
    const DiffReport none = compare(kCornell, dir / "lost.exr", outside);
    EXPECT_TRUE(none.types[0].region.empty());
    EXPECT_EQ(none.types[0].pixels, 0u);
    EXPECT_EQ(none.verdict, DiffVerdict::Pass);
}

TEST(Diff, CoverageMovedToTheBackgroundFailsOnTheTotalsButMovedToAnotherNameDoesNot) {
    TempDir dir;
    const Source s = load(kCornell, kType);
    const Id id = *s.manifest.find(kName);
    const Id other = *s.manifest.find("sphere_?_2");
    Source background = s;
    Source renamed = s;
    for (int y = kBlock.ymin; y <= kBlock.ymax; ++y)
        for (int x = kBlock.xmin; x <= kBlock.xmax; ++x)
            for (std::size_t r = 0; r < 6; ++r)
                if (s.ranks.id_at(x, y, r) == id) {
                    background.ranks.ids(r)[s.ranks.index(x, y)] = 0.0f;  // the ID of an unused rank
                    background.ranks.coverages(r)[s.ranks.index(x, y)] = 0.0f;
                    renamed.ranks.ids(r)[s.ranks.index(x, y)] = id_to_float(other);
                }
    write(dir / "background.exr", {background});
    write(dir / "moved.exr", {renamed});

    const TypeDiff to_background = compare(kCornell, dir / "background.exr").types[0];
    EXPECT_EQ(to_background.totals.verdict, DiffVerdict::Fail);
    EXPECT_GT(to_background.totals.sum_a, to_background.totals.sum_b);

    const TypeDiff moved = compare(kCornell, dir / "moved.exr").types[0];
    EXPECT_EQ(moved.totals.verdict, DiffVerdict::Pass);
    EXPECT_EQ(moved.totals.max_abs, 0.0);
    EXPECT_EQ(moved.differing_names(), 2u);
    EXPECT_EQ(named(moved, kName).verdict, DiffVerdict::Fail);
    EXPECT_EQ(named(moved, "sphere_?_2").verdict, DiffVerdict::Fail);
    EXPECT_DOUBLE_EQ(named(moved, kName).sum_a - named(moved, kName).sum_b,
                     named(moved, "sphere_?_2").sum_b - named(moved, "sphere_?_2").sum_a);
}

TEST(Diff, ARenamedNameIsOnlyInAAndOnlyInB) {
    TempDir dir;
    Source s = load(kCornell, kType);
    Manifest renamed;
    for (const ManifestEntry& e : s.manifest.entries()) renamed.add(e.name == kName ? "Rect_right" : e.name, e.id);
    s.manifest = renamed;
    write(dir / "renamed.exr", {s});
    const DiffReport r = compare(kCornell, dir / "renamed.exr");
    const TypeDiff& t = r.types[0];
    EXPECT_EQ(t.only_in_a, std::vector<std::string>{kName});
    EXPECT_EQ(t.only_in_b, std::vector<std::string>{"Rect_right"});
    // The pixels kept their ID, so both names have the same matte in both files: a warning.
    EXPECT_EQ(t.differing_names(), 0u);
    EXPECT_EQ(t.verdict, DiffVerdict::Warn);
    EXPECT_EQ(named(t, "Rect_right").sum_a, named(t, kName).sum_b);
}

TEST(Diff, ANameWithAnotherIdIsAManifestDifference) {
    TempDir dir;
    Source s = load(kCornell, kType);
    const Id id = *s.manifest.find(kName);
    const Id moved = id_from_name("another hash");
    Manifest changed;
    for (const ManifestEntry& e : s.manifest.entries()) changed.add(e.name, e.name == kName ? moved : e.id);
    s.manifest = changed;
    for (std::size_t r = 0; r < 6; ++r)
        for (std::size_t i = 0; i < s.ranks.plane_size(); ++i)
            if (id_from_float(s.ranks.ids(r)[i]) == id) s.ranks.ids(r)[i] = id_to_float(moved);
    write(dir / "rehashed.exr", {s});
    const TypeDiff t = compare(kCornell, dir / "rehashed.exr").types[0];
    ASSERT_EQ(t.manifest_differences.size(), 1u);
    EXPECT_EQ(t.manifest_differences[0].name, kName);
    EXPECT_EQ(t.manifest_differences[0].id_a, id);
    EXPECT_EQ(t.manifest_differences[0].id_b, moved);
    // The name's matte, each file's ID in each file, is the same.
    EXPECT_EQ(named(t, kName).max_abs, 0.0);
    EXPECT_EQ(t.verdict, DiffVerdict::Warn);
}

TEST(Diff, IdsThatNoManifestNamesAreComparedById) {
    TempDir dir;
    Source s = load(kCornell, kType);
    s.manifest = Manifest();
    write(dir / "a.exr", {s});
    const Id id = *load(kCornell, kType).manifest.find(kName);
    scale_coverage(s.ranks, id, 0.5f);
    write(dir / "b.exr", {s});
    const TypeDiff t = compare(dir / "a.exr", dir / "b.exr").types[0];
    ASSERT_EQ(t.names.size(), 7u);  // the seven IDs the pixels hold
    EXPECT_EQ(t.differing_names(), 1u);
    const CoverageDiff& halved = named(t, format_float_id(id));
    EXPECT_EQ(halved.name.front(), '<');
    EXPECT_NE(halved.name[1], '<');
    EXPECT_EQ(halved.verdict, DiffVerdict::Fail);
    EXPECT_DOUBLE_EQ(halved.sum_b, halved.sum_a / 2.0);
    // Against the original, every name is only in A, and its hash finds its pixels in B.
    const TypeDiff named_vs_unnamed = compare(kCornell, dir / "a.exr").types[0];
    EXPECT_EQ(named_vs_unnamed.only_in_a.size(), 7u);
    EXPECT_EQ(named_vs_unnamed.differing_names(), 0u);
    EXPECT_EQ(named_vs_unnamed.names.size(), 7u);
}

TEST(Diff, ThresholdsAndPercentThresholdsAsIdiff) {
    TempDir dir;
    Source s = load(kCornell, kType);
    const Id id = *s.manifest.find(kName);
    // A small change on a few pixels: +0.01 coverage on 10 pixels of the name.
    int changed = 0;
    for (std::size_t i = 0; i < s.ranks.plane_size() && changed < 10; ++i)
        if (id_from_float(s.ranks.ids(0)[i]) == id && s.ranks.coverages(0)[i] == 1.0f) {
            s.ranks.coverages(0)[i] = 0.99f;
            ++changed;
        }
    ASSERT_EQ(changed, 10);
    write(dir / "b.exr", {s});
    const double difference = 1.0 - static_cast<double>(0.99f);
    const double percent = 100.0 * 10.0 / (960.0 * 540.0);

    DiffOptions o;
    EXPECT_EQ(compare(kCornell, dir / "b.exr", o).verdict, DiffVerdict::Fail);  // defaults 1e-6
    const CoverageDiff d = named(compare(kCornell, dir / "b.exr", o).types[0], kName);
    EXPECT_EQ(d.pixels_over_fail, 10u);
    EXPECT_DOUBLE_EQ(d.max_abs, difference);
    EXPECT_DOUBLE_EQ(d.percent_over_fail, percent);
    EXPECT_DOUBLE_EQ(d.mean_abs, 10.0 * difference / (960.0 * 540.0));

    o.thresholds.fail = 0.02;  // under the failure threshold, over the warning one
    EXPECT_EQ(compare(kCornell, dir / "b.exr", o).verdict, DiffVerdict::Warn);
    o.thresholds.warn = difference;  // a pixel must differ by more than the threshold
    EXPECT_EQ(compare(kCornell, dir / "b.exr", o).verdict, DiffVerdict::Pass);

    DiffOptions p;
    p.thresholds.fail_percent = percent * 1.01;  // 10 pixels are allowed to fail...
    p.thresholds.warn_percent = percent * 1.01;
    EXPECT_EQ(compare(kCornell, dir / "b.exr", p).verdict, DiffVerdict::Pass);
    p.thresholds.fail_percent = percent * 0.99;  // ...9 are not
    EXPECT_EQ(compare(kCornell, dir / "b.exr", p).verdict, DiffVerdict::Fail);
    p.thresholds.fail_percent = 100.0;
    p.thresholds.hard_fail = 0.005;  // but no pixel by more than this
    EXPECT_EQ(compare(kCornell, dir / "b.exr", p).verdict, DiffVerdict::Fail);
    p.thresholds.hard_fail = 0.02;
    p.thresholds.hard_warn = 0.005;
    EXPECT_EQ(compare(kCornell, dir / "b.exr", p).verdict, DiffVerdict::Warn);
}

TEST(Diff, ASelectionComparesOnlyWhatItSelects) {
    TempDir dir;
    write_without_name(dir / "b.exr");
    DiffOptions o;
    o.selection = "sphere*, has_*";
    const DiffReport r = compare(kCornell, dir / "b.exr", o);
    EXPECT_EQ(r.verdict, DiffVerdict::Pass);  // the changed name and the totals of others are left out
    ASSERT_EQ(r.types[0].names.size(), 3u);
    EXPECT_EQ(r.types[0].names[0].name, "has_*_asterisk");
    EXPECT_GT(r.types[0].totals.sum_a, 0.0);
    o.selection = "Rect_*";
    EXPECT_EQ(compare(kCornell, dir / "b.exr", o).verdict, DiffVerdict::Fail);
    // An entry that matches nothing in either file is a warning; one type only, by name.
    o.selection = "nothing*";
    o.type = kType;
    const DiffReport none = compare(kCornell, dir / "b.exr", o);
    ASSERT_EQ(none.warnings.size(), 1u);
    EXPECT_EQ(none.warnings[0].code, "no-match");
    EXPECT_TRUE(none.types[0].names.empty());
}

TEST(Diff, TheDiffImageHoldsTheLargestDifferenceAndWhoseItIs) {
    TempDir dir;
    write_without_name(dir / "b.exr");
    DiffOptions o;
    o.image = true;
    const CryptomatteFile a = CryptomatteFile::open(kCornell);
    const CryptomatteFile b = CryptomatteFile::open(dir / "b.exr");
    const DiffReport r = diff(a, b, o);
    const TypeDiff& t = r.types[0];
    const CoverageDiff& lost = named(t, kName);
    const auto [x, y] = *lost.worst_pixel;
    EXPECT_EQ(t.image.at(x, y, 0), static_cast<float>(lost.max_abs));
    EXPECT_EQ(t.image.at(x, y, 1), 0.0f);  // "Rect_[]_right" sorts first
    EXPECT_EQ(t.image.at(0, 0, 1), -1.0f);  // nothing differs there

    // Written as EXR: both channels; per name: one file for the one differing name.
    const auto files = write_diff(a, b, r, dir / "diff.exr");
    ASSERT_EQ(files.size(), 1u);
    const FloatImage image = read_image(dir / "diff.exr");
    EXPECT_EQ(image.channels, (std::vector<std::string>{"max_abs", "name"}));
    EXPECT_EQ(image.at(x, y, 0), static_cast<float>(lost.max_abs));
    const auto per_name = write_diff(a, b, diff(a, b), dir / "{name}.exr");
    ASSERT_EQ(per_name, std::vector<fs::path>{dir / "Rect____right.exr"});
    const FloatImage one = read_image(per_name[0]);
    EXPECT_DOUBLE_EQ(one.sum(), lost.sum_a - lost.sum_b);
    EXPECT_THROW(write_diff(a, b, r, kCornell), Error);  // never over an input
}

TEST(Diff, ANanCoverageIsADifferenceNeverAPass) {
    TempDir dir;
    Source s = load(kCornell, kType);
    const Id id = *s.manifest.find(kName);
    std::size_t at = 0;
    while (id_from_float(s.ranks.ids(0)[at]) != id) ++at;
    s.ranks.coverages(0)[at] = std::numeric_limits<float>::quiet_NaN();
    write(dir / "nan.exr", {s});
    const TypeDiff t = compare(kCornell, dir / "nan.exr").types[0];
    const CoverageDiff& d = named(t, kName);
    EXPECT_EQ(d.verdict, DiffVerdict::Fail);
    EXPECT_EQ(d.max_abs, std::numeric_limits<double>::infinity());
    EXPECT_EQ(d.pixels_over_fail, 1u);
    EXPECT_EQ(t.differing_names(), 1u);
    // NaN against the same NaN: equal.
    EXPECT_EQ(compare(dir / "nan.exr", dir / "nan.exr").verdict, DiffVerdict::Pass);
}

TEST(Diff, TypesOnlyInOneFileWarnAndNoCommonTypeIsAnError) {
    TempDir dir;
    write(dir / "two.exr", {load(kMultichannel, "crypto_asset"), load(kMultichannel, "crypto_object")});
    const DiffReport r = compare(kMultichannel, dir / "two.exr");
    EXPECT_EQ(r.types_only_in_a, std::vector<std::string>{"crypto_material"});
    EXPECT_EQ(r.verdict, DiffVerdict::Warn);
    try {
        compare(kMultichannel, kCornell);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  kMultichannel.string() + ": no Cryptomatte type is in both files: this file has crypto_asset, "
                                           "crypto_material, crypto_object; " + kCornell +
                      " has uCryptoWildcard");
    }
}

TEST(Diff, JsonHoldsTheSchemaFields) {
    const nlohmann::json j = nlohmann::json::parse(to_json(compare(kCornell, kCornell)));
    EXPECT_EQ(j["verdict"], "pass");
    const auto& type = j["types"][0];
    EXPECT_EQ(type["type"], kType);
    for (const char* key : {"names", "totals", "only_in_a", "only_in_b", "manifest_differences", "structure", "verdict"})
        EXPECT_TRUE(type.contains(key)) << key;
    const auto& name = type["names"][0];
    for (const char* key : {"name", "max_abs", "mean_abs", "pixels_over_fail", "pixels_over_warn", "sum_a", "sum_b",
                            "verdict", "id_a", "id_b", "worst_pixel"})
        EXPECT_TRUE(name.contains(key)) << key;
    EXPECT_EQ(name["name"], "Rect_[]_right");
    EXPECT_EQ(name["id_a"], "5dd125b2");
}

// ---- the command -----------------------------------------------------------------------------

namespace {


}  // namespace

TEST(CliDiff, ExitCodesAndTheReport) {
    TempDir dir;
    write(dir / "same.exr", {load(kCornell, kType)});
    write_without_name(dir / "lost.exr");
    const std::string a = kCornell;

    CommandResult same = cli({"diff", a, (dir / "same.exr").string()});
    EXPECT_EQ(same.exit_code, 0) << same.err;
    EXPECT_EQ(same.out.substr(0, same.out.find('\n')), a + " vs " + (dir / "same.exr").string() + ": pass");
    EXPECT_NE(same.out.find("uCryptoWildcard: pass, 0 of 7 names differ, over 960x540 pixels"), std::string::npos)
        << same.out;
    EXPECT_NE(same.out.find("structure (no failure): compression: zips / zip"), std::string::npos) << same.out;

    CommandResult lost = cli({"diff", a, (dir / "lost.exr").string()});
    EXPECT_EQ(lost.exit_code, 1) << lost.err;
    EXPECT_NE(lost.out.find("uCryptoWildcard: fail, 1 of 7 names differ"), std::string::npos) << lost.out;
    EXPECT_NE(lost.out.find("    fail  Rect_[]_right: max_abs 1.00000024 at 772,0; mean_abs 0.0992; 53395 pixels (10.3%) over 1e-06"), std::string::npos) << lost.out;

    // --warn equal to --fail: one count, not the same one twice.
    CommandResult one = cli({"diff", a, (dir / "lost.exr").string(), "--warn", "0.5", "--fail", "0.5"});
    EXPECT_NE(one.out.find("    fail  Rect_[]_right: max_abs 1.00000024 at 772,0; mean_abs 0.0992; 51440 pixels "
                           "(9.923%) over 0.5; sums 51411.4461 and 0\n"),
              std::string::npos)
        << one.out;

    // Everything allowed to differ by up to 1.01: warn-level only.
    CommandResult warned = cli({"diff", a, (dir / "lost.exr").string(), "--fail", "1.01"});
    EXPECT_EQ(warned.exit_code, 3) << warned.out;

    CommandResult missing = cli({"diff", a, (dir / "nope.exr").string()});
    EXPECT_EQ(missing.exit_code, 4);
    EXPECT_NE(missing.err.find((dir / "nope.exr").string()), std::string::npos) << missing.err;

    EXPECT_EQ(cli({"diff", a, a, "--failpercent", "101"}).exit_code, 2);
    EXPECT_EQ(cli({"diff", a, a, "--frames", "1-3"}).exit_code, 2);
    EXPECT_EQ(cli({"diff", a, a, "-o", (dir / "x.foo").string()}).exit_code, 2);
    CommandResult help = cli({"diff", "--help"});
    EXPECT_NE(help.out.find("4 could not compare"), std::string::npos);
}

TEST(CliDiff, JsonAndDiffImage) {
    TempDir dir;
    const std::string a = kCornell;
    CommandResult r = cli({"diff", a, a, "--json", "-o", (dir / "d.exr").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["schema_version"], 1);
    EXPECT_EQ(j["verdict"], "pass");
    ASSERT_EQ(j["files"].size(), 1u);
    EXPECT_EQ(j["files"][0]["file"], a);
    EXPECT_EQ(j["files"][0]["b"], a);
    EXPECT_EQ(j["files"][0]["types"][0]["names"].size(), 7u);
    EXPECT_EQ(j["files"][0]["outputs"][0], (dir / "d.exr").string());
    const FloatImage image = read_image(dir / "d.exr");
    EXPECT_EQ(image.sum(0), 0.0);
}

TEST(CliDiff, ASequenceWithAFrameMissingInB) {
    TempDir dir;
    for (const char* name : {"a.1001.exr", "a.1002.exr", "a.1003.exr", "b.1001.exr", "b.1003.exr"})
        fs::copy_file(kCornell, dir / name);
    CommandResult r = cli({"diff", (dir / "a.####.exr").string(), (dir / "b.####.exr").string(), "--quiet"});
    EXPECT_EQ(r.exit_code, 4);
    EXPECT_NE(r.out.find((dir / "a.1001.exr").string() + " vs " + (dir / "b.1001.exr").string() + ": pass"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("3 frames: 2 pass, 0 warn, 0 fail, 1 not compared"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("frame 1002: " + (dir / "b.1002.exr").string()), std::string::npos) << r.err;

    // Every frame both hold: exit 0.
    CommandResult two = cli({"diff", (dir / "a.####.exr").string(), (dir / "b.####.exr").string(), "--frames",
                             "1001,1003", "--json", "--quiet"});
    EXPECT_EQ(two.exit_code, 0) << two.err;
    const nlohmann::json j = nlohmann::json::parse(two.out);
    EXPECT_EQ(j["summary"]["pass"], 2);
    EXPECT_EQ(j["files"][1]["frame"], 1003);

    // One diff image for several frames is a usage error, before any work.
    CommandResult one = cli({"diff", (dir / "a.####.exr").string(), (dir / "b.####.exr").string(), "--frames",
                             "1001,1003", "-o", (dir / "d.exr").string()});
    EXPECT_EQ(one.exit_code, 2) << one.err;
    EXPECT_FALSE(fs::exists(dir / "d.exr"));
}
