// Label maps: each pixel's dominant ID, for segmentation (a hard mask per name, one image).
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/id.h>
#include <cryptomatte/image.h>
#include <cryptomatte/rank_image.h>

#include <cstdint>
#include <optional>
#include <vector>

namespace cryptomatte {

// A pixel belongs to the ID with the largest coverage there: an ID's coverage summed over the
// ranks that hold it, never rank 0's ID alone (Blender's ranks are unsorted in about one pixel
// in eight). The background takes part with 1 - the coverage of every non-zero ID, as ID 0.
// Ties go to the smaller ID, so the background wins its ties. A pixel whose winner is the
// background, or an ID outside the selection, is unlabelled (0).
struct LabelMap {
    struct Label {
        Id id = kBackgroundId;
        std::uint64_t pixels = 0;  // pixels it wins
        double coverage = 0;       // its coverage summed over those pixels
    };

    Box window;  // the pixels labelled, display coordinates
    Box display_window;
    std::vector<std::uint32_t> labels;  // row-major over `window`; k > 0 is table[k - 1]
    std::vector<Label> table;           // every ID that wins a pixel, in ascending ID order

    std::uint32_t at(int x, int y) const noexcept {
        return labels[static_cast<std::size_t>(y - window.ymin) * static_cast<std::size_t>(window.width()) +
                      static_cast<std::size_t>(x - window.xmin)];
    }
};

// `selected` limits the labels to those IDs (nullptr: every ID). Selected IDs still compete
// with the others: a pixel an unselected object dominates is unlabelled, not given to the
// selected ID beneath it. `region` and `threads` as for mattes; pixels outside the data window
// are 0.
LabelMap compute_labels(const CryptomatteFile& file, const CryptomatteType& type, const IdSet* selected = nullptr,
                        const std::optional<Box>& region = std::nullopt, int threads = 0);

// The same over ranks already in memory.
LabelMap compute_labels(const RankImage& ranks, const IdSet* selected = nullptr,
                        const std::optional<Box>& region = std::nullopt, int threads = 0);

// The winner of one pixel's samples, as compute_labels decides it (kBackgroundId when the
// background wins): `ids` and `coverages` hold `count` ranks.
Id dominant_id(const float* ids, const float* coverages, std::size_t count, std::size_t stride = 1) noexcept;

}  // namespace cryptomatte
