// A scene as the renderer sees it, once read (see scene_json.h and docs/scene-format.md):
// camera, render settings, output variants, a light, materials and objects.
#pragma once

#include <cryptomatte/image.h>
#include <cryptomatte/render/filter.h>
#include <cryptomatte/render/names.h>
#include <cryptomatte/render/shape.h>
#include <cryptomatte/render/transform.h>
#include <cryptomatte/writer.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cryptomatte::render {

struct Material {
    std::string name;  // full name, e.g. "grass:blade_mat"
    Vec3 colour{0.8, 0.8, 0.8};
    double opacity = 1.0;  // non-refractive; 1 is opaque
};

struct Object {
    std::string name;          // full name, e.g. "ns:obj", "ns1:ns2:obj", "/a/b/c"
    std::size_t material = 0;  // into Scene::materials
    Shape shape;
    Motion motion;
};

// A pinhole, or a thin lens when fstop > 0. Units are metres (see docs/renderer.md for the
// lens model: focal length from the film width and the field of view).
struct Camera {
    int width = 320;
    int height = 240;
    Vec3 position;
    Vec3 look_at{0.0, 0.0, -1.0};
    Vec3 up{0.0, 1.0, 0.0};
    double fov = 40.0;            // horizontal, degrees
    double film_width = 36.0;     // millimetres
    double fstop = 0.0;           // 0: pinhole
    double focus_distance = 0.0;  // along the view axis; 0: the distance to look_at
    double shutter_open = 0.0;    // the exposed part of the motion, in [0, 1]
    double shutter_close = 1.0;
};

// Arnold writes ID 0 with the background's coverage (coverages sum to 1); Cycles leaves it
// out (they sum to alpha). Both keep it in the denominator.
enum class Background { Explicit, Omit };

struct CryptoType {
    std::string name;  // e.g. "CryptoObject"
    NameRule rule = NameRule::Object;
};

std::vector<CryptoType> standard_types();

// Scanline: exact analytic coverage of polygons. Raycast: n × n stratified samples per pixel.
enum class RenderMethod { Scanline, Raycast };

struct RenderSettings {
    RenderMethod method = RenderMethod::Scanline;
    // n: n × n stratified samples per pixel (raycast), or of time and lens (scanline, with
    // motion blur or depth of field; a static pinhole render needs one).
    int samples = 4;
    // The scanline method's tessellation of spheres and discs: the most a polygon may stray
    // from the surface, in pixels at the object's nearest distance from the camera.
    double chordal_error = 0.05;
    Filter filter = GaussianFilter{2.0};
    int ranks = 6;
    Background background = Background::Explicit;
    std::vector<CryptoType> types = standard_types();  // empty: beauty only
    std::optional<Box> crop;                           // the data window; default the whole image
    // A matte list (docs/matte-list.md) of object names rendered as holdouts: they hide what is
    // behind them but give no colour, alpha or ID; their share goes to the background, and their
    // names to no manifest. Two renders whose holdouts split the objects merge into the whole
    // (`cryptomatte merge --mode objects`).
    std::string holdout;
    int tile_size = 32;
    std::uint64_t seed = 0;
};

// A single directional light, Lambert shading over an ambient floor; ambient 1 is flat colour.
struct Light {
    Vec3 direction{0.4, 0.7, 1.0};  // towards the light
    double ambient = 0.3;
};

struct Scene {
    std::filesystem::path file;                 // where it was read from, for messages
    std::vector<std::filesystem::path> inputs;  // the scene and the files it reads
    Camera camera;
    RenderSettings render;
    CryptomatteWriteOptions output;
    Light light;
    std::vector<Material> materials;
    std::vector<Object> objects;

    // The pixels rendered: the crop, or the whole image.
    Box data_window() const;
    Box display_window() const { return Box{0, 0, camera.width - 1, camera.height - 1}; }
};

}  // namespace cryptomatte::render
