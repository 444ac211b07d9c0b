// cryptomatte-render: renders a JSON scene into a beauty + Cryptomatte EXR.
#include <cryptomatte/error.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/parallel.h>
#include <cryptomatte/render/progress.h>
#include <cryptomatte/render/render.h>
#include <cryptomatte/render/scene_json.h>

#include "exit_code.h"
#include "usage.h"

#include <CLI/CLI.hpp>
#include <OpenEXR/OpenEXRConfig.h>
#include <fmt/format.h>

#include <cstdio>
#include <iostream>
#include <optional>
#include <unistd.h>

namespace {

using namespace cryptomatte;
using namespace cryptomatte::render;
using cli::kFailure;
using cli::kSuccess;
using cli::kUsage;

void print_error(const std::string& message) {
    fmt::print(stderr, "cryptomatte-render: error: {}\n", message);
}

// Command-line values that replace the scene's own.
struct Overrides {
    std::string method;
    std::optional<int> samples;
    std::string resolution;
    std::string filter;
    std::optional<int> ranks;
    std::string background;
    std::string types;
    std::string suffixes;
    std::string manifest_hex;
    std::string crop;
    std::string holdout;
    std::string compression;
    std::optional<int> seed;
    bool sidecar = false;
    bool multi_part = false;
    bool half_ranks = false;
};

std::vector<int> integers(const std::string& text, std::size_t count, const char* separators,
                          const std::string& option, const std::string& form) {
    std::vector<int> values;
    std::size_t at = 0;
    while (at <= text.size()) {
        const std::size_t end = text.find_first_of(separators, at);
        const std::string part = text.substr(at, end == std::string::npos ? end : end - at);
        std::size_t used = 0;
        int value = 0;
        try {
            value = std::stoi(part, &used);
        } catch (const std::exception&) {
            used = std::string::npos;
        }
        if (used != part.size() || part.empty() || value < 0)
            throw Error({}, option, fmt::format("expected {}, not '{}'", form, text));
        values.push_back(value);
        if (end == std::string::npos) break;
        at = end + 1;
    }
    if (values.size() != count)
        throw Error({}, option, fmt::format("expected {}, not '{}'", form, text));
    return values;
}

// "CryptoObject,CryptoMaterial", or "none".
std::vector<CryptoType> parse_types(const std::string& list) {
    std::vector<CryptoType> types;
    if (list == "none") return types;
    std::size_t at = 0;
    for (;;) {
        const std::size_t end = list.find(',', at);
        const std::string name = list.substr(at, end == std::string::npos ? end : end - at);
        bool found = false;
        for (const CryptoType& t : standard_types())
            if (t.name == name) {
                types.push_back(t);
                found = true;
            }
        if (!found)
            throw Error({}, "--types",
                        fmt::format("'{}' is not CryptoObject, CryptoAsset or "
                                    "CryptoMaterial (or 'none')",
                                    name));
        if (end == std::string::npos) return types;
        at = end + 1;
    }
}

// Throws Error naming the option; a usage error.
void apply(const Overrides& o, Scene& scene) {
    RenderSettings& r = scene.render;
    if (!o.method.empty()) r.method = o.method == "raycast" ? RenderMethod::Raycast : RenderMethod::Scanline;
    if (o.samples) r.samples = *o.samples;
    if (!o.resolution.empty()) {
        const auto wh = integers(o.resolution, 2, "x", "--resolution", "WIDTHxHEIGHT");
        if (wh[0] < 1 || wh[1] < 1) throw Error({}, "--resolution", "must be at least 1x1");
        scene.camera.width = wh[0];
        scene.camera.height = wh[1];
    }
    if (!o.filter.empty()) {
        const auto colon = o.filter.find(':');
        const std::string type = o.filter.substr(0, colon);
        try {
            double width = default_filter_width(type);
            if (colon != std::string::npos) {
                std::size_t used = 0;
                const std::string w = o.filter.substr(colon + 1);
                width = std::stod(w, &used);
                if (used != w.size()) throw std::invalid_argument(w);
            }
            r.filter = make_filter(type, width);
        } catch (const Error& e) {
            throw Error({}, "--filter", e.reason());
        } catch (const std::exception&) {
            throw Error({}, "--filter",
                        fmt::format("expected TYPE or TYPE:WIDTH, not '{}'", o.filter));
        }
    }
    if (o.ranks) r.ranks = *o.ranks;
    if (!o.background.empty())
        r.background = o.background == "explicit" ? Background::Explicit : Background::Omit;
    if (!o.types.empty()) r.types = parse_types(o.types);
    if (!o.crop.empty()) {
        const auto b = integers(o.crop, 4, ",", "--crop", "XMIN,YMIN,XMAX,YMAX");
        r.crop = Box{b[0], b[1], b[2], b[3]};
    }
    if (o.seed) r.seed = std::uint64_t(*o.seed);
    if (!o.holdout.empty()) r.holdout = o.holdout;
    CryptomatteWriteOptions& out = scene.output;
    if (!o.suffixes.empty())
        out.suffixes = *parse_channel_suffixes(o.suffixes);  // checked by IsMember
    if (!o.manifest_hex.empty())
        out.manifest_hex =
            o.manifest_hex == "float_bits" ? ManifestHex::FloatBits : ManifestHex::RawHash;
    if (!o.compression.empty()) out.compression = o.compression;
    if (o.sidecar) out.sidecar_manifests = true;
    if (o.multi_part) out.multi_part = true;
    if (o.half_ranks) out.half_ranks = true;
}

}  // namespace

int main(int argc, char** argv) {
    cryptomatte::remove_unfinished_outputs_on_signals();  // an interrupted render leaves no temporary
    CLI::App app{
        "Render a JSON scene (docs/scene-format.md) into one EXR: premultiplied RGBA beauty plus Cryptomatte "
        "ranks and manifests. The scanline method (the default) computes each pixel's exact visible area of "
        "every polygon; the ray caster (--method raycast) samples n x n rays per pixel, to check it.",
        "cryptomatte-render"};
    app.set_version_flag("--version", fmt::format("cryptomatte-render {} (OpenEXR {})",
                                                  CRYPTOMATTE_VERSION, OPENEXR_VERSION_STRING));
    app.footer("Exit codes: 0 success, 1 failure, 2 usage error.");
    std::string scene_path;
    std::string output;
    int threads = 0;
    bool quiet = false;
    Overrides o;
    app.add_option("SCENE", scene_path, "The scene, JSON")->required();
    app.add_option("-o,--output", output, "The EXR to write")->required();
    app.add_option("--threads", threads, "Render threads; 0 for every core")
        ->check(CLI::Range(0, 1024));
    app.add_flag("-q,--quiet", quiet, "No progress bar and no stats on stderr");
    app.add_flag("--sidecar", o.sidecar, "Manifests in sidecar files <stem>.<type>.json");
    app.add_option("--method", o.method,
                   "scanline (default): exact analytic coverage of polygons; raycast: n x n stratified "
                   "samples per pixel, an independent check")
        ->check(CLI::IsMember({"scanline", "raycast"}));
    app.add_option("--samples", o.samples,
                   "n: n x n stratified samples per pixel (raycast), or of time and lens (scanline, with "
                   "motion blur or depth of field)")
        ->check(CLI::Range(1, 256));
    app.add_option("--resolution", o.resolution, "Image size, WIDTHxHEIGHT");
    app.add_option("--filter", o.filter,
                   "box, triangle, gaussian or blackman_harris, optionally :WIDTH");
    app.add_option("--ranks", o.ranks, "Ranks to keep per type")->check(CLI::Range(1, 200));
    app.add_option("--background", o.background, "Background ID 0 in the ranks, or left out")
        ->check(CLI::IsMember({"explicit", "omit"}));
    app.add_option("--types", o.types,
                   "Comma-separated standard types to write, or 'none' for beauty only");
    app.add_option("--crop", o.crop, "Data window XMIN,YMIN,XMAX,YMAX (inclusive pixels)");
    app.add_option("--holdout", o.holdout,
                   "A matte list of object names rendered as holdouts: no colour, alpha or ID, their share the background's");
    app.add_option("--seed", o.seed, "Sampling seed")->check(CLI::Range(0, 2147483647));
    app.add_option("--suffixes", o.suffixes, "Rank channel suffixes")
        ->check(CLI::IsMember({"RGBA", "rgba", "red/green/blue/alpha"}));
    app.add_option("--manifest-hex", o.manifest_hex, "Manifest hex: the float bits or the raw hash")
        ->check(CLI::IsMember({"float_bits", "raw_hash"}));
    app.add_flag("--multi-part", o.multi_part, "Beauty in part 'rgba', each type in its own part");
    app.add_flag("--half-ranks", o.half_ranks, "Half-float ranks (for testing decoders' refusal)");
    app.add_option("--compression", o.compression, "EXR compression")
        ->check(CLI::IsMember(lossless_compressions()));

    if (const auto stop = cli::parse_command_line(app, argc, argv, "cryptomatte-render")) return *stop;

    try {
        // An output format that cannot hold a render is a usage error, found before any work.
        check_output_format(output, "cryptomatte-render", {0, true});
    } catch (const Error& e) {
        cli::print_usage_error("cryptomatte-render", {}, e.what());
        return kUsage;
    }

    Scene scene;
    try {
        scene = load_scene(scene_path);
    } catch (const Error& e) {
        print_error(e.what());
        return kFailure;
    }
    try {
        apply(o, scene);
    } catch (const Error& e) {
        print_error(e.what());
        return kUsage;
    }

    try {
        // Refuse a bad output before spending the render on it.
        check_output_path(output, WriteOptions{scene.inputs});
        RenderOptions options;
        init_openexr_threads(threads);  // the EXR writer's compression
        std::optional<ProgressBar> bar;
        if (!quiet && ::isatty(STDERR_FILENO)) {
            bar.emplace(stderr);
            options.progress = [&](double fraction) { bar->update(fraction); };
        }
        const RenderResult result = cryptomatte::render::render(scene, options, threads);
        if (bar) bar->finish();
        write_render(output, scene, result, threads);
        if (!quiet) fmt::print(stderr, "{}wrote {}\n", format_stats(result.stats), output);
    } catch (const Error& e) {
        print_error(e.what());
        return kFailure;
    } catch (const std::exception& e) {
        print_error(fmt::format("{}: {}", output, e.what()));
        return kFailure;
    }
    return kSuccess;
}
