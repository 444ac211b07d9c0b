// Fitting long names into the space a widget has: they are cut in the middle, since
// production names differ at both ends (build://project/SHOT_NAME/.../GROUP/leaf_012).
#pragma once

#include <QString>

namespace cryptomatte::viewer {

// Tooltips wider than this would run off the screen, where Qt cuts them at the end.
inline constexpr int kTooltipChars = 120;

// `text` cut to at most `max_chars` characters by replacing its middle with "…".
inline QString elide_middle(const QString& text, int max_chars) {
    if (text.size() <= max_chars || max_chars < 3) return text;
    const int keep = max_chars - 1;
    int head = (keep + 1) / 2;
    int tail = keep - head;
    // Never split a surrogate pair (a character outside the BMP).
    if (text.at(head - 1).isHighSurrogate()) --head;
    if (text.at(text.size() - tail).isLowSurrogate()) --tail;
    return text.left(head) + QChar(0x2026) + text.right(tail);
}

}  // namespace cryptomatte::viewer
