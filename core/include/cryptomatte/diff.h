// Semantic diff of two Cryptomatte files: their mattes compared name by name, so rank order,
// rank count, channel spelling, compression, part layout and manifest order cannot make two
// files that mean the same differ, and a real change cannot hide among permuted rank values.
// For renderer and pipeline regression tests; `cryptomatte diff` prints this report.
// Thresholds follow OpenImageIO's idiff (docs/cli.md, "diff").
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/id.h>
#include <cryptomatte/image.h>
#include <cryptomatte/image_io.h>

#include <cstddef>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace cryptomatte {

// Pass: within tolerance; Warn: warn-level differences only; Fail: fail-level differences.
enum class DiffVerdict { Pass, Warn, Fail };
const char* to_string(DiffVerdict verdict) noexcept;  // "pass", "warn", "fail"

// As idiff's: a pixel is over `fail` (`warn`) when its absolute coverage difference is larger;
// a comparison fails when more than `fail_percent` percent of the pixels are over `fail`, or
// one pixel differs by more than `hard_fail` (and likewise warns).
struct DiffThresholds {
    double warn = 1e-6;
    double fail = 1e-6;
    double warn_percent = 0.0;
    double fail_percent = 0.0;
    double hard_warn = std::numeric_limits<double>::infinity();
    double hard_fail = std::numeric_limits<double>::infinity();
};

struct DiffOptions {
    // The type to compare (as CryptomatteFile::type takes it); empty: every type both hold.
    std::string type;
    // A matte list (docs/matte-list.md) resolved in each file; empty: every name of either
    // manifest and every ID the pixels hold.
    std::string selection;
    DiffThresholds thresholds;
    // The pixels compared, display coordinates; default the union of the two display windows
    // (a region outside it compares nothing).
    std::optional<Box> region;
    // Fill TypeDiff::image: per pixel, the largest difference and whose it is.
    bool image = false;
};

// One name's matte in A against B, or the per-pixel totals, over the union of the display
// windows.
struct CoverageDiff {
    // The manifest name, "<float>" for an ID no manifest names, "(total)" for the totals.
    std::string name;
    // The ID compared in each file: the file's own manifest ID, or the other manifest's for a
    // name only one of them holds (a name's ID is its hash). Unset for the totals.
    std::optional<Id> id_a;
    std::optional<Id> id_b;
    double max_abs = 0.0;
    double mean_abs = 0.0;  // over every pixel of the union
    std::size_t pixels_over_warn = 0;
    std::size_t pixels_over_fail = 0;
    double percent_over_warn = 0.0;
    double percent_over_fail = 0.0;
    // The first pixel (in row order) with the largest difference; only when max_abs > 0.
    std::optional<std::pair<int, int>> worst_pixel;
    double sum_a = 0.0;  // the coverage sums
    double sum_b = 0.0;
    DiffVerdict verdict = DiffVerdict::Pass;
};

// The same name with another ID in each manifest (another hash, or an edited manifest).
struct ManifestDifference {
    std::string name;
    Id id_a = 0;
    Id id_b = 0;
};

// How the two store the type, when it differs: reported, never a failure by itself.
// `what` is "ranks", "channel suffixes", "compression", "parts", "pixel type", "layers",
// "data window", "display window", "manifest source" or "unsorted ranks" (pixels whose
// coverage is not in descending rank order).
struct StructureDifference {
    std::string what;
    std::string a;
    std::string b;
};

struct TypeDiff {
    std::string type;
    Box region;              // the union of the display windows, within DiffOptions::region
    std::size_t pixels = 0;  // in it
    // Every compared name, sorted, then the IDs no manifest names, by ID.
    std::vector<CoverageDiff> names;
    CoverageDiff totals;
    std::vector<std::string> only_in_a;  // names of one manifest only, sorted
    std::vector<std::string> only_in_b;
    std::vector<ManifestDifference> manifest_differences;
    std::vector<StructureDifference> structure;
    // The worst of the names and the totals; names of one manifest only and manifest
    // differences are at least Warn.
    DiffVerdict verdict = DiffVerdict::Pass;
    // With DiffOptions::image, over `region`: "max_abs", the largest difference of any name,
    // and "name", the index in `names` of that name (-1 where nothing differs).
    FloatImage image;

    // The names whose own verdict is not Pass.
    std::size_t differing_names() const noexcept;
};

struct DiffReport {
    std::filesystem::path a;
    std::filesystem::path b;
    std::vector<TypeDiff> types;
    std::vector<std::string> types_only_in_a;  // Warn, without DiffOptions::type
    std::vector<std::string> types_only_in_b;
    // The files' and types' warnings, and selection entries that matched nothing in either
    // file (an entry that matches in one file only is a difference, not a warning).
    Warnings warnings;
    DiffVerdict verdict = DiffVerdict::Pass;
};

// One pass over the rank channels of both files, a block of rows at a time (never an image per
// name: memory is a block of each file, plus a few dozen bytes of statistics per name and
// thread), on up to `threads` threads (0: every core). Counts, maxima and the worst pixel are
// the same whatever the threads; the sums (mean_abs, sum_a, sum_b) may differ in their last
// digits, being added in another order. A NaN coverage on one side differs by infinity. Throws Error when a
// type cannot be compared: DiffOptions::type missing from either file, an unusable type, a
// bad selection, or no type both files hold.
DiffReport diff(const CryptomatteFile& a, const CryptomatteFile& b, const DiffOptions& options = {},
                int threads = 0);

// |matte in A - matte in B| of one compared name of `type`, over the type's region, in
// channel "A": for `cryptomatte diff -o '{name}.exr'`, one differing name at a time.
FloatImage diff_image(const CryptomatteFile& a, const CryptomatteFile& b, const TypeDiff& type,
                      const CoverageDiff& name, int threads = 0);

// Writes the differences of `report` (made by diff() of `a` and `b`) to `output`, and returns
// the files written. A plain path gets one image over the union of the types' regions: in
// .exr and .tif, "max_abs" and "name" of each type (TypeDiff::image; prefixed "TYPE." when
// several types were compared), so DiffOptions::image must have been set; in .png, "Y", the
// largest difference of any type. A {name} pattern gets one single-channel diff_image() per
// name whose verdict is not Pass ({name} as Decryptomatte's stems; "TYPE_" in front when several
// types were compared), and nothing when no name differs. The inputs are never overwritten.
std::vector<std::filesystem::path> write_diff(const CryptomatteFile& a, const CryptomatteFile& b,
                                              const DiffReport& report, const std::filesystem::path& output,
                                              const WriteOptions& write = {}, int threads = 0);

// The report as JSON text, the form `cryptomatte diff --json` prints per file (docs/cli.md).
std::string to_json(const DiffReport& report);

}  // namespace cryptomatte
