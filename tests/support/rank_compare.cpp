#include "rank_compare.h"

#include <cryptomatte/file.h>

#include <fmt/format.h>

#include <cmath>

namespace cryptomatte::test {

std::vector<CoverageMap> coverage_maps(const RankImage& ranks) {
    std::vector<CoverageMap> maps(ranks.plane_size());
    for (std::size_t r = 0; r < ranks.rank_count; ++r)
        for (std::size_t i = 0; i < maps.size(); ++i) {
            const float c = ranks.coverages(r)[i];
            if (c != 0.0f) maps[i][id_from_float(ranks.ids(r)[i])] += c;
        }
    return maps;
}

RankDiff compare_ranks(const RankImage& actual, const RankImage& expected,
                       const RankDiffOptions& options) {
    RankDiff diff;
    if (actual.window != expected.window || actual.display_window != expected.display_window) {
        const Box& a = actual.window;
        const Box& e = expected.window;
        diff.summary = fmt::format("windows differ: data {},{}-{},{} vs {},{}-{},{}", a.xmin,
                                   a.ymin, a.xmax, a.ymax, e.xmin, e.ymin, e.xmax, e.ymax);
        return diff;
    }
    diff.comparable = true;
    const std::vector<CoverageMap> got = coverage_maps(actual);
    const std::vector<CoverageMap> want = coverage_maps(expected);
    diff.pixels = got.size();
    const int width = actual.window.width();
    for (std::size_t i = 0; i < got.size(); ++i) {
        double worst = 0.0;
        Id worst_id = 0;
        const auto visit = [&](const CoverageMap& a, const CoverageMap& b) {
            for (const auto& [id, c] : a) {
                const auto it = b.find(id);
                const double d = std::abs(c - (it == b.end() ? 0.0 : it->second));
                if (d > worst) {
                    worst = d;
                    worst_id = id;
                }
            }
        };
        visit(got[i], want[i]);
        visit(want[i], got[i]);
        if (worst > options.fail_threshold) ++diff.failed_pixels;
        if (worst > diff.max_difference) {
            diff.max_difference = worst;
            diff.worst_x = actual.window.xmin + int(i % std::size_t(width));
            diff.worst_y = actual.window.ymin + int(i / std::size_t(width));
            diff.worst_id = worst_id;
        }
    }
    const double percent =
        diff.pixels ? 100.0 * double(diff.failed_pixels) / double(diff.pixels) : 0.0;
    diff.passed = percent <= options.fail_percent && diff.max_difference <= options.hard_fail;
    diff.summary = fmt::format(
        "{} of {} pixels ({:.3f}%) differ by more than {:g}; the largest "
        "difference is {:.3g}, at ({}, {}) for ID {}",
        diff.failed_pixels, diff.pixels, percent, options.fail_threshold, diff.max_difference,
        diff.worst_x, diff.worst_y, format_float_id(diff.worst_id));
    return diff;
}

RankDiff compare_rank_files(const std::filesystem::path& actual,
                            const std::filesystem::path& expected, const std::string& type,
                            const RankDiffOptions& options) {
    const CryptomatteFile a = CryptomatteFile::open(actual);
    const CryptomatteFile e = CryptomatteFile::open(expected);
    return compare_ranks(read_ranks(a, a.type(type)), read_ranks(e, e.type(type)), options);
}

}  // namespace cryptomatte::test
