// Colour layers and the beauty (colour_layers.h): the layouts renderers write.
#include <cryptomatte/image.h>

#include <gtest/gtest.h>

using namespace cryptomatte;

namespace {

std::vector<std::string> labels(const std::vector<ColourLayer>& layers) {
    std::vector<std::string> out;
    for (const ColourLayer& l : layers) out.push_back(l.label());
    return out;
}

std::string beauty_of(const std::vector<std::string>& channels) {
    const auto beauty = find_beauty(colour_layers(channels));
    return beauty ? beauty->label() : "(none)";
}

}  // namespace

TEST(ColourLayers, EverySpellingOfRedGreenBlue) {
    const auto layers = colour_layers({"diffuse.R", "diffuse.G", "diffuse.B", "A", "B", "G", "R", "normals.X",
                                       "normals.Y", "normals.Z", "spec.red", "spec.green", "spec.blue", "spec.alpha",
                                       "ao.r", "ao.g", "depth.Z", "half.R", "half.G"});
    EXPECT_EQ(labels(layers), (std::vector<std::string>{"R, G, B", "diffuse", "spec"}));
    EXPECT_EQ(layers[0].rgb, (std::array<std::string, 3>{"R", "G", "B"}));
    EXPECT_EQ(layers[0].alpha, "A");
    EXPECT_EQ(layers[1].alpha, "");
    EXPECT_EQ(layers[2].rgb[1], "spec.green");
    EXPECT_EQ(layers[2].alpha, "spec.alpha");
}

TEST(ColourLayers, TheBeautyAsRenderersWriteIt) {
    // Arnold, V-Ray, Karma, Nuke: the unnamed layer, whatever else there is.
    EXPECT_EQ(beauty_of({"diffuse.R", "diffuse.G", "diffuse.B", "R", "G", "B", "A"}), "R, G, B");
    // Blender's multilayer EXR: <view layer>.Combined, before its other passes.
    EXPECT_EQ(beauty_of({"ViewLayer.DiffCol.R", "ViewLayer.DiffCol.G", "ViewLayer.DiffCol.B", "ViewLayer.Combined.R",
                         "ViewLayer.Combined.G", "ViewLayer.Combined.B", "ViewLayer.Combined.A"}),
              "ViewLayer.Combined");
    EXPECT_EQ(beauty_of({"Combined.r", "Combined.g", "Combined.b"}), "Combined");
    // Multi-part files with the beauty in a part named rgba.
    EXPECT_EQ(beauty_of({"diffuse.R", "diffuse.G", "diffuse.B", "rgba.R", "rgba.G", "rgba.B"}), "rgba");
    // One colour layer: that one. Several, none of them named as a beauty: none.
    EXPECT_EQ(beauty_of({"shadow.R", "shadow.G", "shadow.B"}), "shadow");
    EXPECT_EQ(beauty_of({"shadow.R", "shadow.G", "shadow.B", "diffuse.R", "diffuse.G", "diffuse.B"}), "(none)");
    EXPECT_EQ(beauty_of({"Y", "normals.X"}), "(none)");
    EXPECT_EQ(beauty_of({}), "(none)");
    // "NotCombined" is no Combined layer.
    EXPECT_EQ(beauty_of({"NotCombined.R", "NotCombined.G", "NotCombined.B", "x.R", "x.G", "x.B"}), "(none)");
}
