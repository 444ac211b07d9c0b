// Mattes: per pixel, the sum of coverage over every rank whose ID is in the set.
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/id_set.h>
#include <cryptomatte/image.h>
#include <cryptomatte/rank_image.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace cryptomatte {

struct MatteOptions {
    // The pixels to produce, in display coordinates; default the display window.
    // Pixels outside the data window are 0.
    std::optional<Box> region;
    bool clamp = false;  // clamp to [0, 1]; off by default, like Nuke
    int threads = 0;     // 0: all hardware threads
};

// One channel per set, computed in a single streaming pass over the rank channels of
// `type` (extract-all). Channel c is named `names[c]` when given, else "matte<c>".
FloatImage compute_mattes(const CryptomatteFile& file, const CryptomatteType& type,
                          const std::vector<IdSet>& sets, const MatteOptions& options = {},
                          const std::vector<std::string>& names = {});

// The same, handed over block by block of rows (in order, covering the whole region,
// rows outside the data window as zeros) instead of held whole: for outputs too large to
// keep, such as every matte of a large file. The block is reused between calls.
void stream_mattes(const CryptomatteFile& file, const CryptomatteType& type,
                   const std::vector<IdSet>& sets, const MatteOptions& options,
                   const std::vector<std::string>& names,
                   const std::function<void(const FloatImage& block)>& consume);

// The same over ranks already in memory.
FloatImage compute_mattes(const RankImage& ranks, const std::vector<IdSet>& sets,
                          const MatteOptions& options = {}, const std::vector<std::string>& names = {});

// A single matte in channel "A".
FloatImage compute_matte(const CryptomatteFile& file, const CryptomatteType& type,
                         const IdSet& set, const MatteOptions& options = {});

}  // namespace cryptomatte
