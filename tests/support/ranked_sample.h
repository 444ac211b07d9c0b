// An 8x6 file of hand-made ranks for the per-pixel rules every dominant-ID and per-name figure
// follows (labels.h, coverage_stats.h). Row by row:
//  y 0: a 0.4 then b 0.3 + b 0.3 (unsorted, as Blender writes): b holds the most, 0.6, not rank 0's a.
//  y 1: a 0.5, b 0.5: a tie, to the smaller ID.
//  y 2: a 0.3 alone: the background holds 0.7.
//  y 3: ID 0 written as a rank with 0.5, then a 0.5.
//  y 4: c 1.0 in x < 4, nothing elsewhere.
//  y 5: a with coverage 0: nothing held.
#pragma once

#include "support/fixtures.h"
#include "support/synthetic_exr.h"

#include <filesystem>

namespace cryptomatte::test {

inline std::filesystem::path write_ranked_sample(const TempDir& dir) {
    SyntheticExr spec;
    spec.pixel = [](int x, int y) -> RankList {
        switch (y) {
        case 0: return {{kA, 0.4f}, {kB, 0.3f}, {kB, 0.3f}};
        case 1: return {{kA, 0.5f}, {kB, 0.5f}};
        case 2: return {{kA, 0.3f}};
        case 3: return {{kBackgroundId, 0.5f}, {kA, 0.5f}};
        case 4: return x < 4 ? RankList{{kC, 1.0f}} : RankList{};
        default: return {{kA, 0.0f}};
        }
    };
    spec.with_metadata(manifest_of({"a", "b", "c"}));
    write_exr(dir / "ranked.exr", spec);
    return dir / "ranked.exr";
}

}  // namespace cryptomatte::test
