// What a frame shows of each ID: per-ID figures of one type from one pass over its ranks, for
// hosts that list a large manifest by what the frame holds (the viewer's manifest, `names
// --stats --visible`, Python's Type.stats).
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/id.h>
#include <cryptomatte/image.h>
#include <cryptomatte/rank_image.h>

#include <cstddef>
#include <optional>
#include <vector>

namespace cryptomatte {

struct IdFigures {
    Id id = 0;
    // Pixels where some rank holds the ID with a non-zero coverage (a pixel once, however many
    // of its ranks hold it).
    std::size_t pixels = 0;
    // The coverage summed over every rank and pixel: the sum of the ID's matte.
    double area = 0.0;
    // Pixels where the ID is the top rank: the largest coverage there (summed over the ranks
    // that hold it, so unsorted ranks, as Blender writes, count as sorted ones), ties to the
    // smaller ID, the background left out.
    std::size_t top_pixels = 0;
    Box box;  // the pixels holding it
};

struct CoverageStats {
    Box region;                  // the pixels looked at: the region asked for, within the data window
    std::vector<IdFigures> ids;  // every non-zero ID some pixel holds, by ID

    // The figures of `id`, or null when no pixel holds it.
    const IdFigures* find(Id id) const noexcept;
};

// One pass over the ranks of `type` within `region` (default the display window), clipped to
// the data window. The counts and boxes are the same at any thread count; the areas may differ
// in their last digits, being added in another order.
CoverageStats coverage_stats(const CryptomatteFile& file, const CryptomatteType& type,
                             const std::optional<Box>& region = std::nullopt, int threads = 0);

// The same from ranks in memory.
CoverageStats coverage_stats(const RankImage& ranks, const std::optional<Box>& region = std::nullopt,
                             int threads = 0);

}  // namespace cryptomatte
