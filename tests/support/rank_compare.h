// Test support: compares the ranks of one Cryptomatte type as per-pixel ID→coverage maps, so
// that rank order, channel layout and ties cannot fail a comparison that the pixels' meaning
// passes. In the style of OpenImageIO's idiff: a comparison fails when more than
// `fail_percent` of the pixels differ by more than `fail_threshold`, or any pixel by more
// than `hard_fail`, or when the windows differ.
#pragma once

#include <cryptomatte/id.h>
#include <cryptomatte/rank_image.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace cryptomatte::test {

using CoverageMap = std::map<Id, double>;  // ID 0 (background) included; zero coverages left out

// Per pixel of the window, row-major.
std::vector<CoverageMap> coverage_maps(const RankImage& ranks);

struct RankDiffOptions {
    double fail_threshold = 1e-6;
    double fail_percent = 0.0;
    double hard_fail = 1e-5;
};

struct RankDiff {
    bool comparable = false;  // same windows
    std::size_t pixels = 0;
    std::size_t failed_pixels = 0;  // differing by more than fail_threshold
    double max_difference = 0.0;    // over every ID of every pixel, a missing ID counting as 0
    int worst_x = 0;
    int worst_y = 0;
    Id worst_id = 0;
    bool passed = false;
    std::string summary;  // one line for a failure message
};

RankDiff compare_ranks(const RankImage& actual, const RankImage& expected,
                       const RankDiffOptions& options = {});

// Reads `type` from both files (CryptomatteFile::open + read_ranks) and compares.
RankDiff compare_rank_files(const std::filesystem::path& actual,
                            const std::filesystem::path& expected, const std::string& type,
                            const RankDiffOptions& options = {});

}  // namespace cryptomatte::test
