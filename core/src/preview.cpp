#include <cryptomatte/matte.h>
#include <cryptomatte/parallel.h>
#include <cryptomatte/nodes/preview_node.h>

#include "exr/exr_access.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace cryptomatte {

std::array<float, 3> preview_color(Id id) noexcept {
    int exponent = 0;
    const float mantissa = std::frexp(std::fabs(id_to_float(id)), &exponent);
    std::array<float, 3> colour{};
    constexpr float kFactors[3] = {1.0f, 16.0f, 64.0f};
    // fmod(v, 0.25) for v >= 0, exactly: v * 4 and its floor / 4 are exact, and the
    // difference is exact (Sterbenz), at a fraction of fmodf's cost.
    for (int c = 0; c < 3; ++c) {
        const float v = mantissa * kFactors[c];
        colour[c] = v - 0.25f * std::floor(v * 4.0f);
    }
    return colour;
}

FloatImage compute_preview(const RankImage& ranks, PreviewMode mode, const IdSet* highlight,
                           const std::optional<Box>& region_, int threads) {
    const Box region = region_.value_or(ranks.display_window());
    FloatImage image(region, ranks.display_window(), {"R", "G", "B"});
    const Box active = region.intersect(ranks.window());
    if (active.empty()) return image;

    FloatImage matte;
    if (highlight) matte = compute_mattes(ranks, {*highlight}, {}, {}, region, threads);
    // The gizmo's palette sums the first four ranks.
    const std::size_t palette_ranks = std::min<std::size_t>(4, ranks.rank_count());
    parallel_for(active.ymin, active.ymax + 1, thread_count(threads),
                         [&](int from, int to) {
        // Neighbouring pixels mostly hold the same IDs: each rank keeps its last colour.
        float last_id[4];
        std::array<float, 3> last_colour[4];
        for (std::size_t r = 0; r < palette_ranks; ++r) {
            last_id[r] = 0.0f;
            last_colour[r] = preview_color(0);
        }
        for (int y = from; y < to; ++y)
            for (int x = active.xmin; x <= active.xmax; ++x) {
                const std::size_t in = ranks.index(x, y);
                float rgb[3] = {0, 0, 0};
                for (std::size_t r = 0; r < palette_ranks; ++r) {
                    const float coverage = ranks.coverages(r)[in];
                    if (coverage == 0.0f) continue;
                    const float id = ranks.ids(r)[in];
                    // Compared as bits: a NaN ID is still one ID.
                    if (std::memcmp(&id, &last_id[r], sizeof id) != 0) {
                        last_id[r] = id;
                        last_colour[r] = preview_color(id_from_float(id));
                    }
                    const auto& colour = last_colour[r];
                    for (int c = 0; c < 3; ++c) rgb[c] += colour[c] * coverage;
                }
                if (mode == PreviewMode::Edges && ranks.rank_count() > 1) {
                    const float e = std::min(1.0f, 2.0f * ranks.coverages(1)[in]);
                    for (float& v : rgb) v = v * (1.0f - e) + e;
                }
                const std::size_t out = image.index(x, y);
                if (highlight) {
                    const float m = std::clamp(matte.plane(0)[out], 0.0f, 1.0f);
                    rgb[0] += (1.0f - rgb[0]) * m;
                    rgb[1] += (1.0f - rgb[1]) * m;
                }
                for (int c = 0; c < 3; ++c) image.plane(static_cast<std::size_t>(c))[out] = rgb[c];
            }
    }, 8);
    return image;
}

}  // namespace cryptomatte
