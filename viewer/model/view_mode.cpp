#include "model/view_mode.h"

namespace cryptomatte::viewer {

const char* to_string(ViewMode mode) noexcept {
    switch (mode) {
        case ViewMode::Beauty: return "beauty";
        case ViewMode::Colors: return "colors";
        case ViewMode::Edges: return "edges";
        case ViewMode::Matte: return "matte";
        case ViewMode::Highlight: return "highlight";
        case ViewMode::Outline: return "outline";
    }
    return "beauty";
}

const char* label(ViewMode mode) noexcept {
    switch (mode) {
        case ViewMode::Beauty: return "Beauty";
        case ViewMode::Colors: return "Preview colours";
        case ViewMode::Edges: return "Edges";
        case ViewMode::Matte: return "Matte";
        case ViewMode::Highlight: return "Beauty + selection";
        case ViewMode::Outline: return "Outline";
    }
    return "Beauty";
}

std::optional<ViewMode> parse_view_mode(std::string_view text) noexcept {
    for (ViewMode mode : kViewModes)
        if (text == to_string(mode)) return mode;
    return std::nullopt;
}

}  // namespace cryptomatte::viewer
