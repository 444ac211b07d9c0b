// A float image with named channels over a pixel window, as the matte functions
// produce it, and its colour layers. Planar storage: channel c occupies
// pixels[c * width * height ...].
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

// Inclusive pixel bounds, as EXR windows are; y grows downwards.
struct Box {
    int xmin = 0;
    int ymin = 0;
    int xmax = -1;
    int ymax = -1;

    int width() const noexcept { return xmax - xmin + 1; }
    int height() const noexcept { return ymax - ymin + 1; }
    bool empty() const noexcept { return xmax < xmin || ymax < ymin; }
    bool contains(int x, int y) const noexcept {
        return x >= xmin && x <= xmax && y >= ymin && y <= ymax;
    }
    Box intersect(const Box& o) const noexcept;
    // The smallest box holding both; an empty box adds nothing.
    Box united(const Box& o) const noexcept;
    friend bool operator==(const Box&, const Box&) = default;
};

struct FloatImage {
    Box window;  // the pixels held, in display-window coordinates
    Box display_window;
    std::vector<std::string> channels;
    std::vector<float> pixels;
    std::map<std::string, std::string> metadata;  // string attributes to write

    FloatImage() = default;
    FloatImage(Box window, Box display_window, std::vector<std::string> channel_names);

    std::size_t plane_size() const noexcept {
        return static_cast<std::size_t>(window.width()) * static_cast<std::size_t>(window.height());
    }
    float* plane(std::size_t c) noexcept { return pixels.data() + c * plane_size(); }
    const float* plane(std::size_t c) const noexcept { return pixels.data() + c * plane_size(); }
    // Index of (x, y), display coordinates inside `window`, within a plane.
    std::size_t index(int x, int y) const noexcept {
        return static_cast<std::size_t>(y - window.ymin) * static_cast<std::size_t>(window.width()) +
               static_cast<std::size_t>(x - window.xmin);
    }
    float at(int x, int y, std::size_t c = 0) const noexcept { return plane(c)[index(x, y)]; }
    // Sum of one channel over the window, in double.
    double sum(std::size_t c = 0) const noexcept;

    // The index of a channel by name.
    std::optional<std::size_t> find_channel(std::string_view name) const noexcept;
    // The plane of channel `name`, appended (zero-filled) when the image lacks it.
    float* channel(std::string_view name);
    // The same channels and metadata over `region`: pixels outside `window` are 0.
    FloatImage cropped(const Box& region) const;
};

// The colour layers of an image (channels that make RGB, optionally with alpha) and which of
// them is the beauty, as renderers name it: for hosts that show an image beside its mattes.
struct ColourLayer {
    // "" for the unnamed R, G, B; else the layer: "ViewLayer.Combined", "rgba", "diffuse".
    std::string name;
    std::array<std::string, 3> rgb;  // the channels, e.g. "diffuse.R", "diffuse.G", "diffuse.B"
    std::string alpha;               // "" when the layer has none

    // "R, G, B" for the unnamed layer, else the layer's name: for menus and messages.
    std::string label() const;
};

// Every layer whose channels give red, green and blue (suffixes R/G/B, r/g/b or
// red/green/blue, in any case), the unnamed one first, then in the order of their first
// channel in `channels`.
std::vector<ColourLayer> colour_layers(const std::vector<std::string>& channels);

// The beauty among `layers`, as renderers write it: the unnamed R, G, B (Arnold, V-Ray, Karma,
// Nuke); else a "<view layer>.Combined" layer (Blender's multilayer files: the first one);
// else a layer named "rgba" or "beauty" (multi-part files); else the only layer there is.
std::optional<ColourLayer> find_beauty(const std::vector<ColourLayer>& layers);

}  // namespace cryptomatte
