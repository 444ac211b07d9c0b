#include <cryptomatte/image_io.h>
#include <cryptomatte/render/sampler.h>
#include <cryptomatte/render/scene_json.h>

#include "json_field.h"

#include <fmt/format.h>

#include <fstream>
#include <numbers>
#include <sstream>

namespace cryptomatte::render {

namespace fs = std::filesystem;
using detail::Field;
using nlohmann::json;

namespace {

constexpr const char* kShapeKeys[] = {"sphere", "quad", "disc", "mesh"};

std::string read_text(const fs::path& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error(path.string(), {}, "no such file");
    if (!fs::is_regular_file(path, ec)) throw Error(path.string(), {}, "not a regular file");
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    if (!in && !in.eof()) throw Error(path.string(), {}, "cannot read the file");
    return text.str();
}

class SceneReader {
public:
    SceneReader(Scene& scene, const std::string& file) : scene_(scene), file_(file) {}

    void read(const Field& root) {
        root.expect_keys(
            {"camera", "render", "output", "light", "materials", "objects", "scatter"});
        if (auto f = root.find("camera")) read_camera(*f);
        if (auto f = root.find("render")) read_render(*f);
        if (auto f = root.find("output")) read_output(*f);
        if (auto f = root.find("light")) read_light(*f);
        if (auto f = root.find("materials"))
            for (const Field& m : f->items()) define_material(m);
        if (auto f = root.find("objects"))
            for (const Field& o : f->items()) read_object(o);
        if (auto f = root.find("scatter"))
            for (const Field& s : f->items()) read_scatter(s);
    }

private:
    void read_camera(const Field& f) {
        f.expect_keys({"resolution", "position", "look_at", "up", "fov", "focal_length",
                       "film_width", "fstop", "focus_distance", "shutter"});
        Camera& c = scene_.camera;
        if (auto r = f.find("resolution")) {
            const auto size = r->items();
            if (size.size() != 2) r->fail("expected [width, height]");
            c.width = size[0].integer(1, 1 << 16);
            c.height = size[1].integer(1, 1 << 16);
        }
        if (auto p = f.find("position")) c.position = p->vec3();
        if (auto p = f.find("look_at")) c.look_at = p->vec3();
        if (auto p = f.find("up")) c.up = p->vec3();
        if (auto p = f.find("film_width")) c.film_width = p->positive();
        if (auto p = f.find("fov")) c.fov = p->number(1e-3, 179.0);
        if (auto p = f.find("focal_length")) {
            if (f.has("fov")) p->fail("give fov or focal_length, not both");
            c.fov = 2.0 * std::atan(0.5 * c.film_width / p->positive()) * 180.0 / std::numbers::pi;
        }
        if (auto p = f.find("fstop")) c.fstop = p->number(0.0, 1e6);
        if (auto p = f.find("focus_distance")) c.focus_distance = p->positive();
        if (auto p = f.find("shutter")) {
            const auto times = p->items();
            if (times.size() != 2) p->fail("expected [open, close]");
            c.shutter_open = times[0].number(0.0, 1.0);
            c.shutter_close = times[1].number(c.shutter_open, 1.0);
        }
        const Vec3 forward = c.look_at - c.position;
        if (dot(forward, forward) == 0.0) f.fail("position and look_at are the same point");
        const Vec3 side = cross(forward, c.up);
        if (dot(side, side) == 0.0) f.fail("up is parallel to the view direction");
    }

    void read_render(const Field& f) {
        f.expect_keys({"method", "samples", "chordal_error", "filter", "ranks", "background", "types", "crop",
                       "tile_size", "seed"});
        RenderSettings& r = scene_.render;
        if (auto p = f.find("method"))
            r.method = p->choice({"scanline", "raycast"}) == "scanline" ? RenderMethod::Scanline : RenderMethod::Raycast;
        if (auto p = f.find("samples")) r.samples = p->integer(1, 256);
        if (auto p = f.find("chordal_error")) r.chordal_error = p->number(1e-4, 10.0);
        if (auto p = f.find("filter")) r.filter = read_filter(*p);
        if (auto p = f.find("ranks")) r.ranks = p->integer(1, 200);
        if (auto p = f.find("background"))
            r.background = p->choice({"explicit", "omit"}) == "explicit" ? Background::Explicit
                                                                         : Background::Omit;
        if (auto p = f.find("types")) {
            r.types.clear();
            for (const Field& t : p->items()) {
                CryptoType type = read_type(t);
                for (const CryptoType& other : r.types)
                    if (other.name == type.name)
                        t.fail(fmt::format("type {} is given twice", type.name));
                r.types.push_back(type);
            }
        }
        if (auto p = f.find("crop")) {
            const auto b = p->items();
            if (b.size() != 4) p->fail("expected [xmin, ymin, xmax, ymax]");
            const Box crop{b[0].integer(0, 1 << 16), b[1].integer(0, 1 << 16),
                           b[2].integer(0, 1 << 16), b[3].integer(0, 1 << 16)};
            const Box image = scene_.display_window();
            if (crop.empty() || crop.intersect(image) != crop)
                p->fail(
                    fmt::format("the crop must be a non-empty box inside the {}x{} image "
                                "(inclusive pixel bounds)",
                                scene_.camera.width, scene_.camera.height));
            r.crop = crop;
        }
        if (auto p = f.find("tile_size")) r.tile_size = p->integer(1, 4096);
        if (auto p = f.find("seed")) r.seed = std::uint64_t(p->integer(0, 2147483647));
    }

    Filter read_filter(const Field& f) {
        std::string type;
        double width = 0.0;
        if (f.is_string()) {
            type = f.string();
        } else {
            f.expect_keys({"type", "width"});
            type = f["type"].string();
        }
        try {
            width = default_filter_width(type);
        } catch (const Error& e) {
            (f.is_string() ? f : f["type"]).fail(e.reason());
        }
        if (!f.is_string())
            if (auto w = f.find("width")) width = w->number(1e-3, 16.0);
        return make_filter(type, width);
    }

    CryptoType read_type(const Field& f) {
        if (f.is_string()) {
            const std::string name = f.string();
            for (const CryptoType& t : standard_types())
                if (t.name == name) return t;
            f.fail(
                fmt::format("'{}' is not a standard type (CryptoObject, CryptoAsset, "
                            "CryptoMaterial); give {{\"name\": ..., \"rule\": ...}} for others",
                            name));
        }
        f.expect_keys({"name", "rule"});
        CryptoType type;
        type.name = f["name"].string();
        if (type.name.empty()) f["name"].fail("must not be empty");
        const std::string rule = f["rule"].choice({"object", "asset", "material"});
        type.rule = rule == "object"  ? NameRule::Object
                    : rule == "asset" ? NameRule::Asset
                                      : NameRule::Material;
        return type;
    }

    void read_output(const Field& f) {
        f.expect_keys(
            {"suffixes", "manifest_hex", "sidecar", "multi_part", "half_ranks", "compression"});
        CryptomatteWriteOptions& o = scene_.output;
        if (auto p = f.find("suffixes")) {
            o.suffixes = *parse_channel_suffixes(p->choice({"RGBA", "rgba", "red/green/blue/alpha"}));
        }
        if (auto p = f.find("manifest_hex"))
            o.manifest_hex = p->choice({"float_bits", "raw_hash"}) == "float_bits"
                                 ? ManifestHex::FloatBits
                                 : ManifestHex::RawHash;
        if (auto p = f.find("sidecar")) o.sidecar_manifests = p->boolean();
        if (auto p = f.find("multi_part")) o.multi_part = p->boolean();
        if (auto p = f.find("half_ranks")) o.half_ranks = p->boolean();
        if (auto p = f.find("compression"))
            o.compression = p->choice(lossless_compressions());
    }

    void read_light(const Field& f) {
        f.expect_keys({"direction", "ambient"});
        if (auto p = f.find("direction")) {
            scene_.light.direction = p->vec3();
            if (dot(scene_.light.direction, scene_.light.direction) == 0.0)
                p->fail("must not be the zero vector");
        }
        if (auto p = f.find("ambient")) scene_.light.ambient = p->number(0.0, 1.0);
    }

    Material read_material(const Field& f) {
        f.expect_keys({"name", "colour", "color", "opacity"});
        Material m;
        m.name = f["name"].string();
        if (m.name.empty()) f["name"].fail("must not be empty");
        if (f.has("colour") && f.has("color")) f["color"].fail("give colour or color, not both");
        if (auto c = f.find(f.has("color") ? "color" : "colour")) {
            m.colour = c->vec3();
            if (!(m.colour.x >= 0.0 && m.colour.y >= 0.0 && m.colour.z >= 0.0))
                c->fail("components must not be negative");
        }
        if (auto p = f.find("opacity")) m.opacity = p->number(0.0, 1.0);
        return m;
    }

    std::optional<std::size_t> find_material(const std::string& name) const {
        for (std::size_t i = 0; i < scene_.materials.size(); ++i)
            if (scene_.materials[i].name == name) return i;
        return std::nullopt;
    }

    // A material in the list, or inline: inline ones join the list, and may repeat a name
    // only with the same values.
    std::size_t define_material(const Field& f) {
        const Material m = read_material(f);
        if (const auto existing = find_material(m.name)) {
            const Material& e = scene_.materials[*existing];
            if (e.colour == m.colour && e.opacity == m.opacity) return *existing;
            f["name"].fail(
                fmt::format("material '{}' is already defined with other values", m.name));
        }
        scene_.materials.push_back(m);
        return scene_.materials.size() - 1;
    }

    std::size_t material_reference(const Field& f) {
        if (!f.is_string()) return define_material(f);
        const std::string name = f.string();
        if (const auto index = find_material(name)) return *index;
        f.fail(fmt::format("no material named '{}' in /materials", name));
    }

    Pose read_pose(const Field& f) {
        f.expect_keys({"translate", "rotate", "scale"});
        Pose pose;
        if (auto p = f.find("translate")) pose.translate = p->vec3();
        if (auto p = f.find("rotate")) pose.rotate = p->vec3();
        if (auto p = f.find("scale")) {
            pose.scale = p->is_number() ? Vec3{p->number(), p->number(), p->number()} : p->vec3();
            if (pose.scale.x == 0.0 || pose.scale.y == 0.0 || pose.scale.z == 0.0)
                p->fail("scale components must not be 0");
        }
        return pose;
    }

    Motion read_transform(const Field& f) {
        if (f.has("open") || f.has("close")) {
            f.expect_keys({"open", "close"});
            return Motion{read_pose(f["open"]), read_pose(f["close"])};
        }
        const Pose pose = read_pose(f);
        return Motion{pose, pose};
    }

    // Exactly one of the shape keys of `f`.
    Shape read_shape(const Field& f) {
        std::optional<Field> found;
        for (const char* key : kShapeKeys)
            if (auto s = f.find(key)) {
                if (found)
                    s->fail(
                        fmt::format("an object has one shape; {} is given too", found->pointer()));
                found = s;
            }
        if (!found) f.fail("no shape: give one of sphere, quad, disc or mesh");
        const Field& s = *found;
        const std::string& pointer = s.pointer();
        const std::string key = pointer.substr(pointer.rfind('/') + 1);
        if (key == "sphere") {
            s.expect_keys({"radius"});
            return Sphere{s["radius"].positive()};
        }
        if (key == "disc") {
            s.expect_keys({"radius"});
            return Disc{s["radius"].positive()};
        }
        if (key == "quad") {
            s.expect_keys({"size"});
            const Field size = s["size"];
            if (size.is_number()) return Quad{size.positive(), size.positive()};
            const auto wh = size.items();
            if (wh.size() != 2) size.fail("expected a number or [width, height]");
            return Quad{wh[0].positive(), wh[1].positive()};
        }
        return read_mesh(s);
    }

    std::shared_ptr<const Mesh> read_mesh(const Field& f) {
        if (f.has("obj")) {
            f.expect_keys({"obj"});
            const fs::path path = fs::path(file_).parent_path() / f["obj"].string();
            scene_.inputs.push_back(path);
            return load_obj(path);
        }
        f.expect_keys({"vertices", "triangles"});
        auto mesh = std::make_shared<Mesh>();
        for (const Field& v : f["vertices"].items()) mesh->vertices.push_back(v.vec3());
        const long long last = static_cast<long long>(mesh->vertices.size()) - 1;
        for (const Field& t : f["triangles"].items()) {
            const auto corners = t.items();
            if (corners.size() != 3) t.fail("expected 3 vertex indices");
            mesh->triangles.push_back({std::uint32_t(corners[0].integer(0, last)),
                                       std::uint32_t(corners[1].integer(0, last)),
                                       std::uint32_t(corners[2].integer(0, last))});
        }
        if (mesh->triangles.empty()) f["triangles"].fail("a mesh needs at least one triangle");
        mesh->build_bvh();
        return mesh;
    }

    void read_object(const Field& f) {
        f.expect_keys({"name", "material", "transform", "sphere", "quad", "disc", "mesh"});
        Object object;
        object.name = f["name"].string();
        if (object.name.empty()) f["name"].fail("must not be empty");
        object.material = material_reference(f["material"]);
        object.shape = read_shape(f);
        if (auto t = f.find("transform")) object.motion = read_transform(*t);
        scene_.objects.push_back(std::move(object));
    }

    // Many objects from one description: for stress scenes that stay small on disk.
    void read_scatter(const Field& f) {
        f.expect_keys({"count", "seed", "name", "materials", "translate", "rotate", "scale",
                       "velocity", "sphere", "quad", "disc", "mesh"});
        const int count = f["count"].integer(1, 1000000);
        const std::uint64_t seed = f.has("seed") ? std::uint64_t(f["seed"].integer(0, 1 << 30)) : 0;
        const std::string pattern = f["name"].string();
        const auto hole = pattern.find("{i}");
        if (hole == std::string::npos)
            f["name"].fail("must contain {i}, which becomes the object's number");
        std::vector<std::size_t> materials;
        for (const Field& m : f["materials"].items()) materials.push_back(material_reference(m));
        if (materials.empty()) f["materials"].fail("give at least one material");
        const Shape shape = read_shape(f);
        const auto range = [&](const char* key, Vec3 fallback, Vec3& lo, Vec3& hi) {
            lo = hi = fallback;
            const auto r = f.find(key);
            if (!r) return;
            r->expect_keys({"min", "max"});
            const Field a = (*r)["min"];
            const Field b = (*r)["max"];
            lo = a.is_number() ? Vec3{a.number(), a.number(), a.number()} : a.vec3();
            hi = b.is_number() ? Vec3{b.number(), b.number(), b.number()} : b.vec3();
        };
        Vec3 t0, t1, r0, r1, s0, s1, v0, v1;
        range("translate", {}, t0, t1);
        range("rotate", {}, r0, r1);
        range("scale", {1.0, 1.0, 1.0}, s0, s1);
        range("velocity", {}, v0, v1);
        if (s0.x <= 0 || s0.y <= 0 || s0.z <= 0 || s1.x <= 0 || s1.y <= 0 || s1.z <= 0)
            f["scale"].fail("scales must be positive");
        const bool uniform_scale =
            f.has("scale") && f["scale"]["min"].is_number() && f["scale"]["max"].is_number();

        const int digits = static_cast<int>(std::to_string(count - 1).size());
        for (int i = 0; i < count; ++i) {
            std::uint32_t dimension = 0;
            const auto draw = [&] {
                return to_unit(sample_hash(i, 0, std::uint32_t(seed), dimension++, 0x5ca77e5ull));
            };
            const auto pick = [&](const Vec3& lo, const Vec3& hi) {
                const double a = draw(), b = draw(), c = draw();
                return Vec3{lo.x + (hi.x - lo.x) * a, lo.y + (hi.y - lo.y) * b,
                            lo.z + (hi.z - lo.z) * c};
            };
            Object object;
            object.name = pattern.substr(0, hole) + fmt::format("{:0{}d}", i, digits) +
                          pattern.substr(hole + 3);
            object.material = materials[std::size_t(draw() * double(materials.size()))];
            object.shape = shape;
            Pose pose;
            pose.translate = pick(t0, t1);
            pose.rotate = pick(r0, r1);
            pose.scale = pick(s0, s1);
            if (uniform_scale) pose.scale = {pose.scale.x, pose.scale.x, pose.scale.x};
            Pose close = pose;
            close.translate = pose.translate + pick(v0, v1);
            object.motion = Motion{pose, close};
            scene_.objects.push_back(std::move(object));
        }
    }

    Scene& scene_;
    const std::string& file_;
};

}  // namespace

Scene parse_scene(std::string_view text, const fs::path& file) {
    const std::string name = file.string();
    json doc;
    try {
        doc = json::parse(text.begin(), text.end(), nullptr, true, /*ignore_comments=*/true);
    } catch (const json::parse_error& e) {
        // Report a line and column, and nlohmann's explanation without its prefix.
        std::size_t line = 1, column = 1;
        for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
            if (text[i] == '\n') {
                ++line;
                column = 1;
            } else {
                ++column;
            }
        }
        std::string what = e.what();
        if (const auto at = what.find(": ", what.find("column")); at != std::string::npos)
            what = what.substr(at + 2);
        throw Error(name, fmt::format("line {}, column {}", line, column), "invalid JSON: " + what);
    } catch (const json::exception& e) {
        // What else parsing throws carries no position: a number too large for a double
        // ("[json.exception.out_of_range.406] number overflow parsing '1e999'").
        std::string what = e.what();
        if (const auto at = what.find("] "); at != std::string::npos) what = what.substr(at + 2);
        throw Error(name, {}, "invalid JSON: " + what);
    }
    Scene scene;
    scene.file = file;
    scene.inputs.push_back(file);
    SceneReader(scene, name).read(Field(doc, "", name));
    return scene;
}

Scene load_scene(const fs::path& path) { return parse_scene(read_text(path), path); }

std::shared_ptr<const Mesh> load_obj(const fs::path& path) {
    const std::string file = path.string();
    std::istringstream in(read_text(path));
    auto mesh = std::make_shared<Mesh>();
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        std::istringstream words(line);
        std::string tag;
        words >> tag;
        const auto fail = [&](const std::string& why) {
            throw Error(file, fmt::format("line {}", number), why);
        };
        if (tag == "v") {
            Vec3 v;
            if (!(words >> v.x >> v.y >> v.z)) fail("a vertex needs three numbers");
            mesh->vertices.push_back(v);
        } else if (tag == "f") {
            std::vector<std::uint32_t> corners;
            for (std::string corner; words >> corner;) {
                // "v", "v/vt", "v//vn" or "v/vt/vn": only v matters.
                long long index = 0;
                try {
                    index = std::stoll(corner.substr(0, corner.find('/')));
                } catch (const std::exception&) {
                    fail(fmt::format("'{}' is not a vertex index", corner));
                }
                const long long count = static_cast<long long>(mesh->vertices.size());
                const long long resolved = index < 0 ? count + index : index - 1;
                if (index == 0 || resolved < 0 || resolved >= count)
                    fail(fmt::format("vertex index {} is out of range (1 to {})", index, count));
                corners.push_back(std::uint32_t(resolved));
            }
            if (corners.size() < 3) fail("a face needs at least three vertices");
            for (std::size_t i = 1; i + 1 < corners.size(); ++i)
                mesh->triangles.push_back({corners[0], corners[i], corners[i + 1]});
        }
    }
    if (mesh->triangles.empty()) throw Error(file, {}, "no faces");
    mesh->build_bvh();
    return mesh;
}

}  // namespace cryptomatte::render
