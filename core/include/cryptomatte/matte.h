// Mattes: per pixel, the sum of coverage over every rank whose ID is in the set.
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/id.h>
#include <cryptomatte/image.h>
#include <cryptomatte/rank_image.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace cryptomatte {

// Every operation ends with `region` and `threads`, as ImageBufAlgo's do (docs/architecture.md):
// `region` is the pixels to produce, in display coordinates, by default the display window
// (pixels outside the data window are 0); `threads` limits the call (0: every core).

struct MatteOptions {
    bool clamp = false;  // clamp to [0, 1]; off by default, like Nuke
};

// One channel per set, computed in a single streaming pass over the rank channels of
// `type` (extract-all). Channel c is named `names[c]` when given, else "matte<c>".
FloatImage compute_mattes(const CryptomatteFile& file, const CryptomatteType& type,
                          const std::vector<IdSet>& sets, const MatteOptions& options = {},
                          const std::vector<std::string>& names = {},
                          const std::optional<Box>& region = std::nullopt, int threads = 0);

// The same, handed over block by block of rows (in order, covering the whole region,
// rows outside the data window as zeros) instead of held whole: for outputs too large to
// keep, such as every matte of a large file. The block is reused between calls.
void stream_mattes(const CryptomatteFile& file, const CryptomatteType& type,
                   const std::vector<IdSet>& sets, const MatteOptions& options,
                   const std::vector<std::string>& names,
                   const std::function<void(const FloatImage& block)>& consume,
                   const std::optional<Box>& region = std::nullopt, int threads = 0);

// One image per set, each over its own bounding box (the pixels where the set has coverage,
// inside `region`): what a matte costs to hold and to write is then what it covers. The
// pixels are bit-identical to compute_mattes'. A set with no coverage anywhere comes back with
// an empty window. Two decoding passes (the boxes, then the pixels); memory is the sum of the
// boxes, never a block of every channel.
std::vector<FloatImage> compute_cropped_mattes(const CryptomatteFile& file, const CryptomatteType& type,
                                               const std::vector<IdSet>& sets, const MatteOptions& options = {},
                                               const std::vector<std::string>& names = {},
                                               const std::optional<Box>& region = std::nullopt,
                                               int threads = 0);

// The first of those passes alone: each set's bounding box inside `region` (empty where the
// set has no coverage), for a host to see what holding the boxes would cost.
std::vector<Box> matte_boxes(const CryptomatteFile& file, const CryptomatteType& type, const std::vector<IdSet>& sets,
                             const std::optional<Box>& region = std::nullopt, int threads = 0);

// The second pass alone, over boxes matte_boxes() found (a pixel outside its set's box is not
// added; one `boxes` entry per set).
std::vector<FloatImage> compute_cropped_mattes(const CryptomatteFile& file, const CryptomatteType& type,
                                               const std::vector<IdSet>& sets, const std::vector<Box>& boxes,
                                               const MatteOptions& options = {},
                                               const std::vector<std::string>& names = {},
                                               const std::optional<Box>& region = std::nullopt,
                                               int threads = 0);

// The same over ranks already in memory.
FloatImage compute_mattes(const RankImage& ranks, const std::vector<IdSet>& sets,
                          const MatteOptions& options = {}, const std::vector<std::string>& names = {},
                          const std::optional<Box>& region = std::nullopt, int threads = 0);

// A single matte in channel "A".
FloatImage compute_matte(const CryptomatteFile& file, const CryptomatteType& type, const IdSet& set,
                         const MatteOptions& options = {}, const std::optional<Box>& region = std::nullopt,
                         int threads = 0);

}  // namespace cryptomatte
