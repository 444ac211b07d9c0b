// Preview: the keyable colour image of a type's ranks, as a function (for hosts that key the
// same ranks many times, as the viewer does) and as the Preview node, optionally with a
// selection shown.
#pragma once

#include <cryptomatte/id.h>
#include <cryptomatte/image.h>
#include <cryptomatte/node.h>
#include <cryptomatte/rank_image.h>

#include <array>
#include <optional>

namespace cryptomatte {

class PreviewNode : public Node {
public:
    // layer (the Cryptomatte type's name, ""), mode ("colors" | "edges"), matte_list ("",
    // highlighted).
    PreviewNode();

    std::string_view type_name() const noexcept override { return "Preview"; }
    // The IDs matte_list highlights in the input's type, with the warnings for entries
    // that match nothing (as Keyer::selection).
    IdSet selection(const Frame& input, Warnings* warnings = nullptr) const;
    using Node::evaluate;
    Frame evaluate(std::span<const Frame* const> inputs, const std::optional<Box>& region = std::nullopt,
                   int threads = 0) const override;
};

// The keyable colour image, in the Nuke gizmo's palette so artists see the colours they
// know: per channel factor f = 1, 16, 64 for R, G, B, and c = sum over the first four
// ranks of ((m(|id|) * f) mod 0.25) * coverage, m the frexp mantissa in [0.5, 1).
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
