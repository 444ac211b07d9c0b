// A frame as the screen shows it: 8-bit ARGB over the display window, converted from
// scene-linear float through a DisplayTransform. While a large file decodes, rows arrive
// band by band; `row_valid` says which are real so the canvas can stretch the others.
#pragma once

#include <cryptomatte/display_transform.h>

#include <cryptomatte/image.h>

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace cryptomatte::viewer {

struct DisplayImage {
    Box display_window;
    std::vector<std::uint32_t> pixels;  // 0xAARRGGBB, row-major over display_window
    std::vector<std::uint8_t> row_valid;  // per display row; empty when every row is

    int width() const noexcept { return display_window.empty() ? 0 : display_window.width(); }
    int height() const noexcept { return display_window.empty() ? 0 : display_window.height(); }
    bool empty() const noexcept { return pixels.empty(); }
    bool complete() const noexcept { return row_valid.empty(); }
    // Runs of valid rows as [first, last], display coordinates, ascending.
    std::vector<std::pair<int, int>> valid_ranges() const;
    std::uint32_t at(int x, int y) const noexcept {
        return pixels[static_cast<std::size_t>(y - display_window.ymin) *
                          static_cast<std::size_t>(width()) +
                      static_cast<std::size_t>(x - display_window.xmin)];
    }
};

// How strongly Highlight tints the selection (0: not at all, 1: pure yellow).
inline constexpr float kHighlightTint = 0.5f;
inline constexpr float kNearYellow = 0.35f;

inline const std::array<std::string, 3> kRgb = {"R", "G", "B"};

// Channels `rgb` of `image` over its display window (a layer's, e.g. "diffuse.R"); a
// one-channel image shows grey. Pixels outside image.window are black.
DisplayImage to_display(const FloatImage& image, const DisplayTransform& transform,
                        const std::array<std::string, 3>& rgb = kRgb);

// `base` with the edge of the selection drawn over it: the pixels on both sides of where the
// matte (channel 0) crosses 0.5 between 4-neighbours, a line two pixels wide, each in black or
// white, whichever differs more from the pixel beneath in luminance. Unlike the yellow tint it
// reads on yellow palette colours too, and it leaves the pixels inside the selection as they are.
DisplayImage outlined(const DisplayImage& base, const FloatImage& matte);

// `base` with the selection shown: each display colour pushed toward yellow by
// kHighlightTint x matte (channel 0 of `matte`, clamped to [0, 1]). A colour already near
// yellow (every channel within kNearYellow of it) is pushed toward blue instead, so a yellow
// object's selection still shows. Done on display values, so the converted beauty is reused
// while only the selection changes.
DisplayImage tinted(const DisplayImage& base, const FloatImage& matte);

// An image of `display_window` whose rows are all still missing.
DisplayImage blank_display(const Box& display_window);

// Converts the rows `band` holds into `target` and marks them valid.
void paste_rows(DisplayImage& target, const FloatImage& band, const DisplayTransform& transform);

// Marks rows valid without drawing them (outside the data window they stay black).
void mark_rows_valid(DisplayImage& target, int first, int last);

}  // namespace cryptomatte::viewer
