// The keyable colour image, in the Nuke gizmo's palette so artists see the colours they
// know: per channel factor f = 1, 16, 64 for R, G, B, and c = sum over the first four
// ranks of ((m(|id|) * f) mod 0.25) * coverage, m the frexp mantissa in [0.5, 1).
#pragma once

#include <cryptomatte/id.h>
#include <cryptomatte/id_set.h>
#include <cryptomatte/image.h>
#include <cryptomatte/rank_image.h>

#include <array>
#include <optional>

namespace cryptomatte {

enum class PreviewMode {
    Colors,  // the palette
    Edges,   // the palette, brightened toward white by e = min(1, 2 x coverage of rank 1)
};

// The colour one ID contributes per unit of coverage.
std::array<float, 3> preview_color(Id id) noexcept;

// Channels R, G, B over `region` (default: the display window); 0 outside the ranks'
// window. Where `highlight` is given, its matte m pushes R and G toward 1:
// R += (1 - R) m, G += (1 - G) m, so the selection shows yellow.
FloatImage compute_preview(const RankImage& ranks, PreviewMode mode,
                           const IdSet* highlight = nullptr,
                           const std::optional<Box>& region = std::nullopt, int threads = 0);

}  // namespace cryptomatte
