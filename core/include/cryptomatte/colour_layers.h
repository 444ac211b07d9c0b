// The colour layers of an image (channels that make RGB, optionally with alpha) and which of
// them is the beauty, as renderers name it: for hosts that show an image beside its mattes.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace cryptomatte {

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
