// Benchmark, not a test: what Cryptomatte accumulation (the per-pixel ID maps and the
// ranking) adds to a beauty-only render of a scene (the stress scene by default), by either
// method. The two renders alternate and
// the best of each is kept, so that a noisy neighbour does not decide the ratio; CPU time is
// reported beside wall time, since it suffers less when other processes share the cores.
#include <cryptomatte/error.h>
#include <cryptomatte/render/render.h>
#include <cryptomatte/render/scene_json.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <sys/resource.h>

namespace {

// CPU seconds of this process so far, every thread included.
double cpu_seconds() {
    rusage usage{};
    ::getrusage(RUSAGE_SELF, &usage);
    const auto seconds = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
    return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

struct Timing {
    double wall = std::numeric_limits<double>::infinity();
    double cpu = std::numeric_limits<double>::infinity();
};

}  // namespace

int main(int argc, char** argv) {
    using namespace cryptomatte::render;
    CLI::App app{
        "Time the stress scene beauty-only and with Cryptomatte; print both and the "
        "ratio.",
        "render_overhead"};
    std::string scene_path = CRYPTOMATTE_SOURCE_DIR "/samples/scenes/stress.json";
    int threads = 0;
    int repeat = 5;
    int samples = 0;
    std::string resolution;
    std::string method;
    app.add_option("--method", method, "scanline or raycast (default: the scene's)")
        ->check(CLI::IsMember({"scanline", "raycast"}));
    app.add_option("SCENE", scene_path, "The scene (default: samples/scenes/stress.json)");
    app.add_option("--threads", threads, "Render threads; 0 for every core");
    app.add_option("--repeat", repeat, "Renders of each kind; the best counts")
        ->check(CLI::Range(1, 100));
    app.add_option("--samples", samples, "n for n x n samples per pixel (default: the scene's)")
        ->check(CLI::Range(1, 64));
    app.add_option("--resolution", resolution, "WIDTHxHEIGHT (default: the scene's)");
    CLI11_PARSE(app, argc, argv);

    try {
        Scene scene = load_scene(scene_path);
        if (samples > 0) scene.render.samples = samples;
        if (!method.empty()) scene.render.method = method == "raycast" ? RenderMethod::Raycast : RenderMethod::Scanline;
        if (!resolution.empty()) {
            int w = 0, h = 0;
            if (std::sscanf(resolution.c_str(), "%dx%d", &w, &h) != 2 || w < 1 || h < 1) {
                fmt::print(stderr, "render_overhead: error: --resolution: expected WIDTHxHEIGHT\n");
                return 2;
            }
            scene.camera.width = w;
            scene.camera.height = h;
        }
        Scene beauty_only = scene;
        beauty_only.render.types.clear();
        const RenderOptions options;

        Timing beauty, crypto;
        RenderStats stats;
        const auto time = [&](const Scene& s, Timing& best) {
            const double cpu = cpu_seconds();
            const RenderStats st = render(s, options, threads).stats;
            best.cpu = std::min(best.cpu, cpu_seconds() - cpu);
            best.wall = std::min(best.wall, st.seconds);
            return st;
        };
        for (int i = 0; i < repeat; ++i) {
            time(beauty_only, beauty);
            stats = time(scene, crypto);
        }
        fmt::print("scene: {} ({} objects), {}x{}, {}, samples {}, {} filter, {} threads\n", scene_path,
                   scene.objects.size(), stats.width, stats.height,
                   stats.method == RenderMethod::Scanline ? "scanline" : "raycast", describe_samples(stats),
                   stats.filter, stats.threads);
        if (stats.method == RenderMethod::Scanline)
            fmt::print("instants {}, polygons {}, fragments {}; best of {} each, {} types, {} ranks\n", stats.instants,
                       stats.polygons, stats.fragments, repeat, scene.render.types.size(), stats.ranks);
        else
            fmt::print("camera rays {}, surface hits {}; best of {} each, {} types, {} ranks\n", stats.camera_rays,
                       stats.surface_hits, repeat, scene.render.types.size(), stats.ranks);
        fmt::print("beauty only:      {:.3f} s wall, {:.3f} s CPU\n", beauty.wall, beauty.cpu);
        fmt::print("with Cryptomatte: {:.3f} s wall, {:.3f} s CPU\n", crypto.wall, crypto.cpu);
        fmt::print("overhead: {:.1f}% wall (ratio {:.3f}), {:.1f}% CPU (ratio {:.3f})\n",
                   100.0 * (crypto.wall / beauty.wall - 1.0), crypto.wall / beauty.wall,
                   100.0 * (crypto.cpu / beauty.cpu - 1.0), crypto.cpu / beauty.cpu);
    } catch (const cryptomatte::Error& e) {
        fmt::print(stderr, "render_overhead: error: {}\n", e.what());
        return 1;
    }
    return 0;
}
