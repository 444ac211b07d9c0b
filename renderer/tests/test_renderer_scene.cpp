// Scene files: what they say, and errors that name the file and the field (a JSON pointer),
// with unknown keys caught.
#include "support/fixtures.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/render/scene_json.h>
#include <cryptomatte/render/tracer.h>

#include <gtest/gtest.h>

#include <fstream>

using namespace cryptomatte;
using namespace cryptomatte::render;
namespace fs = std::filesystem;

namespace {

// The Error parsing `text` throws, "(no error)" when it parses.
std::string scene_error(std::string_view text) {
    return test::error_text([&] { parse_scene(text, "scene.json"); });
}

const char* kMinimal =
    R"({"objects": [{"name": "a", "material": {"name": "m"}, "sphere": {"radius": 1}}]})";

std::string with_object(const std::string& object) {
    return R"({"materials": [{"name": "m"}], "objects": [)" + object + "]}";
}

}  // namespace

TEST(SceneFormat, ReadsEverySection) {
    const Scene scene = parse_scene(R"({
        // comments are allowed
        "camera": {"resolution": [64, 48], "position": [0, 1, 5], "look_at": [0, 1, 0],
                   "focal_length": 50, "film_width": 36, "fstop": 2.8, "focus_distance": 4,
                   "shutter": [0.25, 0.75]},
        "render": {"samples": 3, "filter": {"type": "blackman_harris"}, "ranks": 8,
                   "background": "omit", "crop": [1, 2, 30, 40], "tile_size": 8, "seed": 9,
                   "types": ["CryptoMaterial", {"name": "crypto_asset", "rule": "asset"}]},
        "output": {"suffixes": "red/green/blue/alpha", "manifest_hex": "raw_hash", "sidecar": true,
                   "multi_part": true, "half_ranks": true, "compression": "piz"},
        "light": {"direction": [0, 1, 0], "ambient": 1},
        "materials": [{"name": "lib:gold", "color": [1, 0.8, 0.2], "opacity": 0.25}],
        "objects": [
            {"name": "ns:ball", "material": "lib:gold", "sphere": {"radius": 2},
             "transform": {"open": {"translate": [1, 0, 0]}, "close": {"translate": [2, 0, 0],
                           "rotate": [0, 0, 90], "scale": 2}}},
            {"name": "/set/card", "material": {"name": "paper", "colour": [1, 1, 1]},
             "quad": {"size": [2, 3]}, "transform": {"scale": [1, 2, 3]}},
            {"name": "disc", "material": "paper", "disc": {"radius": 0.5}},
            {"name": "tri", "material": "paper",
             "mesh": {"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "triangles": [[0, 1, 2]]}}
        ]})",
                                    "scene.json");
    EXPECT_EQ(scene.camera.width, 64);
    EXPECT_NEAR(scene.camera.fov, 2.0 * std::atan(18.0 / 50.0) * 180.0 / std::numbers::pi, 1e-12);
    EXPECT_EQ(scene.camera.fstop, 2.8);
    EXPECT_EQ(scene.camera.shutter_open, 0.25);
    EXPECT_EQ(scene.render.samples, 3);
    EXPECT_EQ(describe(scene.render.filter), "blackman_harris 1.5");
    EXPECT_EQ(scene.render.background, Background::Omit);
    EXPECT_EQ(scene.data_window(), (Box{1, 2, 30, 40}));
    ASSERT_EQ(scene.render.types.size(), 2u);
    EXPECT_EQ(scene.render.types[1].name, "crypto_asset");
    EXPECT_EQ(scene.render.types[1].rule, NameRule::Asset);
    EXPECT_EQ(scene.output.suffixes, ChannelSuffixes::Words);
    EXPECT_EQ(scene.output.manifest_hex, ManifestHex::RawHash);
    EXPECT_TRUE(scene.output.sidecar_manifests && scene.output.multi_part &&
                scene.output.half_ranks);
    EXPECT_EQ(scene.output.compression, "piz");
    ASSERT_EQ(scene.materials.size(), 2u);
    EXPECT_EQ(scene.materials[0].opacity, 0.25);
    ASSERT_EQ(scene.objects.size(), 4u);
    EXPECT_TRUE(scene.objects[0].motion.moving());
    EXPECT_EQ(scene.objects[0].motion.close.scale, (Vec3{2, 2, 2}));
    EXPECT_FALSE(scene.objects[1].motion.moving());
    EXPECT_EQ(scene.objects[1].material, 1u);
    EXPECT_EQ(std::get<Quad>(scene.objects[1].shape).height, 3.0);
    EXPECT_EQ(scene.objects[2].material, 1u);
    EXPECT_EQ(std::get<std::shared_ptr<const Mesh>>(scene.objects[3].shape)->triangles.size(), 1u);
}

TEST(SceneFormat, DefaultsAreArnoldLike) {
    const Scene scene = parse_scene(kMinimal, "scene.json");
    EXPECT_EQ(scene.render.samples, 4);
    EXPECT_EQ(describe(scene.render.filter), "gaussian 2");
    EXPECT_EQ(scene.render.ranks, 6);
    EXPECT_EQ(scene.render.background, Background::Explicit);
    ASSERT_EQ(scene.render.types.size(), 3u);
    EXPECT_EQ(scene.render.types[0].name, "CryptoObject");
    EXPECT_EQ(scene.output.compression, "zip");
    EXPECT_EQ(scene.output.suffixes, ChannelSuffixes::UpperLetters);
    EXPECT_EQ(scene.data_window(), scene.display_window());
}

TEST(SceneFormat, ErrorsNameTheFileAndTheField) {
    EXPECT_EQ(scene_error(R"({"camera": {"fov": "wide"}})"),
              "scene.json: /camera/fov: expected a number, not a string");
    EXPECT_EQ(scene_error(R"({"camera": {"resolution": [64]}})"),
              "scene.json: /camera/resolution: expected [width, height]");
    EXPECT_EQ(scene_error(R"({"materials": [{"name": "m", "opacity": 1.5}]})"),
              "scene.json: /materials/0/opacity: 1.5 is out of range [0, 1]");
    EXPECT_EQ(scene_error(with_object(R"({"material": "m", "sphere": {"radius": 1}})")),
              "scene.json: /objects/0/name: is required");
    EXPECT_EQ(
        scene_error(with_object(R"({"name": "a", "material": "nope", "sphere": {"radius": 1}})")),
        "scene.json: /objects/0/material: no material named 'nope' in /materials");
    EXPECT_EQ(scene_error(with_object(R"({"name": "a", "material": "m"})")),
              "scene.json: /objects/0: no shape: give one of sphere, quad, disc or mesh");
    EXPECT_EQ(
        scene_error(with_object(
            R"({"name": "a", "material": "m", "sphere": {"radius": 1}, "disc": {"radius": 1}})")),
        "scene.json: /objects/0/disc: an object has one shape; /objects/0/sphere is given too");
    EXPECT_EQ(
        scene_error(with_object(R"({"name": "a", "material": "m", "sphere": {"radius": -1}})")),
        "scene.json: /objects/0/sphere/radius: -1 must be positive");
    EXPECT_EQ(
        scene_error(with_object(
            R"({"name": "a", "material": "m", "mesh": {"vertices": [[0,0,0]], "triangles": [[0, 0, 1]]}})")),
        "scene.json: /objects/0/mesh/triangles/0/2: 1 is out of range [0, 0]");
    EXPECT_EQ(scene_error(R"({"render": {"filter": {"type": "mitchell"}}})"),
              "scene.json: /render/filter/type: unknown filter 'mitchell'; use box, triangle, "
              "gaussian or blackman_harris");
    EXPECT_EQ(scene_error(R"({"render": {"background": "black"}})"),
              "scene.json: /render/background: 'black' is not one of 'explicit', 'omit'");
    EXPECT_EQ(scene_error(R"({"render": {"crop": [0, 0, 400, 10]}})"),
              "scene.json: /render/crop: the crop must be a non-empty box inside the 320x240 image "
              "(inclusive pixel bounds)");
    EXPECT_EQ(scene_error(R"({"render": {"types": ["CryptoObject", "CryptoObject"]}})"),
              "scene.json: /render/types/1: type CryptoObject is given twice");
    EXPECT_EQ(scene_error(R"({"output": {"compression": "dwaa"}})"),
              "scene.json: /output/compression: 'dwaa' is not one of 'none', 'rle', 'zips', 'zip', "
              "'piz'");
    EXPECT_EQ(scene_error(R"({"camera": {"position": [0, 0, 0], "look_at": [0, 0, 0]}})"),
              "scene.json: /camera: position and look_at are the same point");
    EXPECT_EQ(scene_error(R"({"materials": [{"name": "m"}, {"name": "m", "opacity": 0.5}]})"),
              "scene.json: /materials/1/name: material 'm' is already defined with other values");
    EXPECT_EQ(scene_error(R"([1, 2])"), "scene.json: /: expected an object, not an array");
}

TEST(SceneFormat, UnknownKeysAreReported) {
    EXPECT_EQ(scene_error(R"({"camrea": {}})"),
              "scene.json: /camrea: unknown key 'camrea' (expected one of: camera, render, output, "
              "light, materials, objects, scatter)");
    EXPECT_EQ(scene_error(with_object(R"({"name": "a", "materal": "m", "sphere": {"radius": 1}})")),
              "scene.json: /objects/0/materal: unknown key 'materal' (expected one of: name, "
              "material, transform, sphere, quad, disc, mesh)");
    EXPECT_EQ(
        scene_error(with_object(
            R"({"name": "a", "material": "m", "sphere": {"radius": 1}, "transform": {"translate": [0,0,0], "rotation": [0,0,0]}})")),
        "scene.json: /objects/0/transform/rotation: unknown key 'rotation' (expected one of: "
        "translate, rotate, scale)");
    // Keys with '/' and '~' are escaped in the pointer.
    EXPECT_EQ(scene_error(R"({"render": {"a/b~c": 1}})").substr(0, 30),
              "scene.json: /render/a~1b~0c: u");
}

TEST(SceneFormat, InvalidJsonGivesLineAndColumn) {
    const std::string text = scene_error("{\n  \"camera\": {\n    \"fov\": 40,\n  }\n}");
    EXPECT_EQ(text.substr(0, 36), "scene.json: line 4, column 3: invali") << text;
}

TEST(SceneFormat, LoadSceneNamesAMissingFile) {
    try {
        load_scene("/nonexistent/scene.json");
        FAIL();
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "/nonexistent/scene.json: no such file");
    }
}

TEST(SceneFormat, ObjFilesAreReadRelativeToTheScene) {
    test::TempDir dir;
    std::ofstream(dir / "quad.obj") << "# a unit quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                       "vn 0 0 1\nf 1//1 2//1 3//1 -1//1\n";
    std::ofstream(dir / "bad.obj") << "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
    std::ofstream(dir / "scene.json")
        << R"({"materials": [{"name": "m"}], "objects": [{"name": "q", "material": "m", "mesh": {"obj": "quad.obj"}}]})";
    const Scene scene = load_scene(dir / "scene.json");
    const auto& mesh = *std::get<std::shared_ptr<const Mesh>>(scene.objects[0].shape);
    EXPECT_EQ(mesh.vertices.size(), 4u);
    ASSERT_EQ(mesh.triangles.size(), 2u);
    EXPECT_EQ(mesh.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
    EXPECT_EQ(scene.inputs.size(), 2u);  // the OBJ is an input too: never overwritten
    try {
        load_obj(dir / "bad.obj");
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.what(),
                  (dir / "bad.obj").string() + ": line 3: vertex index 7 is out of range (1 to 2)");
    }
}

TEST(SceneFormat, ScatterMakesNumberedObjectsDeterministically) {
    const char* text = R"({
        "materials": [{"name": "a"}, {"name": "b"}],
        "scatter": [{"count": 120, "seed": 3, "name": "field:blade_{i}", "materials": ["a", "b"],
                     "quad": {"size": 1}, "translate": {"min": [-5, 0, -5], "max": [5, 0, 5]},
                     "scale": {"min": 0.5, "max": 2}, "velocity": {"min": [1, 0, 0], "max": [1, 0, 0]}}]})";
    const Scene a = parse_scene(text, "s.json");
    const Scene b = parse_scene(text, "s.json");
    ASSERT_EQ(a.objects.size(), 120u);
    EXPECT_EQ(a.objects[0].name, "field:blade_000");
    EXPECT_EQ(a.objects[119].name, "field:blade_119");
    std::set<std::size_t> materials;
    for (std::size_t i = 0; i < a.objects.size(); ++i) {
        const Motion& m = a.objects[i].motion;
        EXPECT_EQ(m.open, b.objects[i].motion.open);
        EXPECT_GE(m.open.translate.x, -5.0);
        EXPECT_LE(m.open.translate.x, 5.0);
        EXPECT_EQ(m.open.translate.y, 0.0);
        EXPECT_EQ(m.open.scale.x, m.open.scale.z);  // a number range is a uniform scale
        EXPECT_DOUBLE_EQ(m.close.translate.x - m.open.translate.x, 1.0);
        materials.insert(a.objects[i].material);
    }
    EXPECT_EQ(materials.size(), 2u);
    EXPECT_EQ(
        scene_error(
            R"({"materials": [{"name": "a"}], "scatter": [{"count": 2, "name": "x", "materials": ["a"], "disc": {"radius": 1}}]})"),
        "scene.json: /scatter/0/name: must contain {i}, which becomes the object's number");
}

TEST(SceneFormat, BundledSamplesLoad) {
    const fs::path folder = fs::path(CRYPTOMATTE_SOURCE_DIR) / "samples/scenes";
    int count = 0;
    for (const auto& entry : fs::directory_iterator(folder)) {
        if (entry.path().extension() != ".json") continue;
        SCOPED_TRACE(entry.path().string());
        const Scene scene = load_scene(entry.path());
        EXPECT_FALSE(scene.objects.empty());
        ++count;
    }
    EXPECT_GE(count, 4);
    EXPECT_GE(load_scene(folder / "stress.json").objects.size(), 1000u);
}

TEST(Tracer, HitsComeFrontToBackAndStopAtTheFirstOpaque) {
    const Scene scene = parse_scene(R"({
        "materials": [{"name": "glass", "opacity": 0.5}, {"name": "wall"}],
        "objects": [
            {"name": "far", "material": "wall", "quad": {"size": 10}, "transform": {"translate": [0, 0, -9]}},
            {"name": "ball", "material": "glass", "sphere": {"radius": 1}, "transform": {"translate": [0, 0, -5]}},
            {"name": "wall", "material": "wall", "quad": {"size": 10}, "transform": {"translate": [0, 0, -7]}},
            {"name": "front", "material": "glass", "disc": {"radius": 1}, "transform": {"translate": [0, 0, -2]}}
        ]})",
                                    "s.json");
    const Tracer tracer(scene);
    std::vector<Hit> hits;
    tracer.trace(Ray{{0, 0, 0}, {0, 0, -1}, 0.0}, hits);
    ASSERT_EQ(hits.size(), 4u);
    EXPECT_EQ(hits[0].object, 3u);
    EXPECT_DOUBLE_EQ(hits[0].t, 2.0);
    EXPECT_EQ(hits[1].object, 1u);  // both faces of the transparent ball
    EXPECT_DOUBLE_EQ(hits[1].t, 4.0);
    EXPECT_DOUBLE_EQ(hits[2].t, 6.0);
    EXPECT_EQ(hits[3].object, 2u);  // the opaque wall ends it; "far" is never reported
    tracer.trace(Ray{{0, 0, 0}, {0, 0, 1}, 0.0}, hits);
    EXPECT_TRUE(hits.empty());
}
