// What the canvas shows. Every mode but Beauty is made by core from the ranks; the
// highlight tints the beauty with the selection's matte.
#pragma once

#include <optional>
#include <string_view>

namespace cryptomatte::viewer {

enum class ViewMode {
    Beauty,  // RGB of the image channels
    Colors,  // the Nuke gizmo's preview palette, selection highlighted
    Edges,  // the palette brightened at edges (rank 1 coverage)
    Matte,  // the selection's matte, grey
    Highlight,  // the beauty with the selection tinted yellow
    Outline,  // the preview colours with the selection's edge drawn, black or white
};

inline constexpr ViewMode kViewModes[] = {ViewMode::Beauty, ViewMode::Colors, ViewMode::Edges,
                                          ViewMode::Matte, ViewMode::Highlight, ViewMode::Outline};

// "beauty", "colors", "edges", "matte", "highlight", "outline": for settings and --mode.
const char* to_string(ViewMode mode) noexcept;
// For menus: "Beauty", "Preview colours", ...
const char* label(ViewMode mode) noexcept;
std::optional<ViewMode> parse_view_mode(std::string_view text) noexcept;

}  // namespace cryptomatte::viewer
