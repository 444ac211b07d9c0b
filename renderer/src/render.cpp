#include <cryptomatte/error.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/parallel.h>
#include <cryptomatte/render/camera.h>
#include <cryptomatte/render/ranking.h>
#include <cryptomatte/render/render.h>
#include <cryptomatte/render/sampler.h>
#include <cryptomatte/render/tessellate.h>
#include <cryptomatte/render/tracer.h>

#include "render_job.h"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <optional>

namespace cryptomatte::render {

namespace detail {

void start_tile(const Job& job, const Box& tile, Scratch& s) {
    const std::size_t types = job.type_count;
    const std::size_t pixels = static_cast<std::size_t>(tile.width()) * tile.height();
    s.rgba.assign(4 * pixels, 0.0);
    s.weight.assign(pixels, 0.0);
    if (s.maps.size() < pixels * types) s.maps.resize(pixels * types);
    for (std::size_t i = 0; i < pixels * types; ++i) s.maps[i].clear();
}

void finish_tile(Job& job, std::size_t tile_index, Scratch& s) {
    const Box tile = job.tiles[tile_index];
    const std::size_t types = job.type_count;
    const bool explicit_background = job.scene.render.background == Background::Explicit;
    const int w = tile.width();
    TileStats& stats = job.tile_stats[tile_index];
    stats.types.resize(types);
    // Normalise by the total weight, for the beauty and for every coverage alike.
    RenderResult& out = job.result;
    for (int y = tile.ymin; y <= tile.ymax; ++y)
        for (int x = tile.xmin; x <= tile.xmax; ++x) {
            const std::size_t p = std::size_t(y - tile.ymin) * w + (x - tile.xmin);
            const double total = s.weight[p];
            const std::size_t at = out.beauty.index(x, y);
            for (std::size_t c = 0; c < 4; ++c)
                out.beauty.plane(c)[at] = total > 0.0 ? float(s.rgba[4 * p + c] / total) : 0.0f;
            for (std::size_t k = 0; k < types; ++k) {
                std::vector<IdWeight>& entries = s.maps[p * types + k].entries();
                const double dropped =
                    write_ranks(entries, total, explicit_background, job.ranks[k], at);
                TypeStats& t = stats.types[k];
                t.max_ids = std::max(t.max_ids, entries.size());
                if (entries.size() > job.ranks[k].rank_count()) {
                    ++t.pixels_with_drops;
                    t.dropped_coverage += dropped;
                    t.max_dropped = std::max(t.max_dropped, dropped);
                }
                if (job.options.keep_full_coverage) {
                    auto& full = out.full_coverage[k][at];
                    full.clear();
                    for (const IdWeight& e : entries) full.push_back({e.id, e.weight / total});
                }
            }
        }
}

}  // namespace detail

namespace {

using detail::Job;
using detail::SampleValue;
using detail::Scratch;

void shade(const Job& job, const Ray& ray, Scratch& s) {
    job.tracer->trace(ray, s.hits);
    SampleValue& v = s.sample;
    v.colour = {};
    v.transmittance = 1.0;
    v.held = 0.0;
    v.shares.clear();
    const double ambient = job.scene.light.ambient;
    for (const Hit& hit : s.hits) {
        const Material& material = job.scene.materials[job.scene.objects[hit.object].material];
        const double fraction = material.opacity * v.transmittance;
        if (fraction > 0.0 && job.holdout[hit.object]) {
            v.held += fraction;
        } else if (fraction > 0.0) {
            const double lambert = std::abs(dot(normalize(hit.normal), job.light));
            v.colour += material.colour * (fraction * (ambient + (1.0 - ambient) * lambert));
            v.shares.push_back({hit.object, fraction});
        }
        v.transmittance =
            material.opacity >= 1.0 ? 0.0 : v.transmittance * (1.0 - material.opacity);
        if (v.transmittance == 0.0) break;
    }
    v.alpha = 1.0 - v.transmittance - v.held;
}

// Renders one tile: every sample of every pixel whose samples can reach it (its own and a
// margin of `job.margin` pixels, regenerated exactly as the neighbouring tile does), so tiles
// are independent and each pixel sums its samples in one fixed order.
template <typename Kernel>
void render_tile(Job& job, const Kernel& kernel, std::size_t tile_index, Scratch& s) {
    const Box tile = job.tiles[tile_index];
    const Scene& scene = job.scene;
    const int w = tile.width();
    detail::start_tile(job, tile, s);
    detail::TileStats& stats = job.tile_stats[tile_index];
    const double r = kernel.radius();
    PixelSampler sampler(scene.render.samples, scene.render.seed);
    for (int qy = tile.ymin - job.margin; qy <= tile.ymax + job.margin; ++qy)
        for (int qx = tile.xmin - job.margin; qx <= tile.xmax + job.margin; ++qx) {
            sampler.start_pixel(qx, qy);
            for (int index = 0; index < sampler.count(); ++index) {
                const CameraSample cs = sampler.sample(index);
                // The tile pixels whose centres lie within the radius.
                const int x0 = std::max(tile.xmin, int(std::ceil(cs.film_x - 0.5 - r)));
                const int x1 = std::min(tile.xmax, int(std::floor(cs.film_x - 0.5 + r)));
                const int y0 = std::max(tile.ymin, int(std::ceil(cs.film_y - 0.5 - r)));
                const int y1 = std::min(tile.ymax, int(std::floor(cs.film_y - 0.5 + r)));
                if (x0 > x1 || y0 > y1) continue;

                shade(job, job.camera.generate(cs), s);
                ++stats.rays;
                stats.hits += s.hits.size();
                for (int py = y0; py <= y1; ++py)
                    for (int px = x0; px <= x1; ++px) {
                        const double weight =
                            kernel.evaluate(cs.film_x - (px + 0.5), cs.film_y - (py + 0.5));
                        if (weight == 0.0) continue;
                        detail::accumulate(job, s.sample, weight,
                                           std::size_t(py - tile.ymin) * w + (px - tile.xmin), s);
                    }
            }
        }
    detail::finish_tile(job, tile_index, s);
}

std::vector<Box> split_tiles(const Box& window, int size) {
    std::vector<Box> tiles;
    for (int y = window.ymin; y <= window.ymax; y += size)
        for (int x = window.xmin; x <= window.xmax; x += size)
            tiles.push_back(Box{x, y, std::min(x + size - 1, window.xmax),
                                std::min(y + size - 1, window.ymax)});
    return tiles;
}

void check(const Scene& scene) {
    const std::string file = scene.file.string();
    const Camera& c = scene.camera;
    if (c.width < 1 || c.height < 1)
        throw Error(file, "/camera/resolution", "must be at least 1x1");
    const Box display = scene.display_window();
    const Box data = scene.data_window();
    if (data.empty() || data.intersect(display) != data)
        throw Error(file, "/render/crop",
                    fmt::format("the crop {},{} to {},{} must lie inside the {}x{} image",
                                data.xmin, data.ymin, data.xmax, data.ymax, c.width, c.height));
    if (scene.render.samples < 1 || scene.render.samples > 256)
        throw Error(file, "/render/samples", "must be between 1 and 256");
    if (scene.render.ranks < 1 || scene.render.ranks > 200)
        throw Error(file, "/render/ranks", "must be between 1 and 200");
    if (scene.render.tile_size < 1) throw Error(file, "/render/tile_size", "must be at least 1");
}

// Each object's ID in each type, and each type's manifest: every name the scene gives it.
void name_objects(const Scene& scene, Job& job) {
    const std::size_t type_count = scene.render.types.size();
    job.ids.resize(scene.objects.size() * type_count);
    job.manifests.resize(type_count);
    job.ranks.assign(type_count, RankImage(job.result.beauty.window, job.result.beauty.display_window,
                                           std::size_t(scene.render.ranks)));
    job.holdout.assign(scene.objects.size(), 0);
    if (!scene.render.holdout.empty()) {
        Manifest objects;
        for (const Object& object : scene.objects) objects.add(object.name, id_from_name(object.name));
        Warnings missing;
        const IdSet held =
            MatteList::parse(scene.render.holdout, {scene.file.string(), "--holdout"}).resolve(&objects, &missing);
        // A typo would hold out nothing (or, excluded, everything): the split would be wrong.
        if (!missing.empty())
            throw Error(scene.file.string(), "--holdout", missing.front().message + " (no object of the scene)");
        for (std::size_t o = 0; o < scene.objects.size(); ++o)
            job.holdout[o] = held.count(id_from_name(scene.objects[o].name)) > 0;
    }
    for (std::size_t o = 0; o < scene.objects.size(); ++o) {
        const Object& object = scene.objects[o];
        for (std::size_t k = 0; k < type_count; ++k) {
            const std::string name = name_for(scene.render.types[k].rule, object.name,
                                              scene.materials[object.material].name);
            job.ids[o * type_count + k] = id_from_name(name);
            if (!job.holdout[o]) job.manifests[k].add(name, id_from_name(name));
        }
    }
}

// Tiles on the shared pool, each thread with scratch of its own. Every tile's pixels are its
// own, so the output is the same at any thread count. Returns the threads used.
int render_tiles(const Scene& scene, const RenderOptions& options, Job& job, int threads_asked) {
    const int threads = std::max(1, std::min(thread_count(threads_asked), int(job.tiles.size())));
    std::vector<Scratch> scratch(static_cast<std::size_t>(threads));
    std::atomic<std::size_t> done{0};
    std::mutex progress_mutex;
    auto last_report = std::chrono::steady_clock::now();
    parallel_chunks(0, int(job.tiles.size()), 1, threads, [&](int from, int to, int slot) {
        Scratch& mine = scratch[std::size_t(slot)];
        if (scene.render.method == RenderMethod::Scanline)
            for (int i = from; i < to; ++i) detail::render_scanline_tile(job, std::size_t(i), mine);
        else
            std::visit([&](const auto& kernel) {
                for (int i = from; i < to; ++i) render_tile(job, kernel, std::size_t(i), mine);
            }, scene.render.filter);
        const std::size_t finished = done += std::size_t(to - from);
        if (!options.progress) return;
        // At most ten reports a second, from whichever thread finished a tile.
        const std::lock_guard lock(progress_mutex);
        const auto now = std::chrono::steady_clock::now();
        if (now - last_report < std::chrono::milliseconds(100)) return;
        last_report = now;
        options.progress(double(finished) / double(job.tiles.size()));
    });
    if (options.progress) options.progress(1.0);
    return threads;
}

// Stats summed in tile order, so they too are the same at any thread count.
RenderStats sum_stats(const Scene& scene, const Job& job, const RenderResult& result, int threads) {
    const Box& data = result.beauty.window;
    RenderStats stats;
    stats.width = scene.camera.width;
    stats.height = scene.camera.height;
    stats.data_window = data;
    stats.strata = scene.render.samples;
    stats.filter = describe(scene.render.filter);
    stats.ranks = scene.render.ranks;
    stats.background = scene.render.background;
    stats.threads = threads;
    stats.pixels = std::size_t(data.width()) * std::size_t(data.height());
    const std::size_t type_count = scene.render.types.size();
    for (std::size_t k = 0; k < type_count; ++k) {
        TypeStats t;
        t.name = scene.render.types[k].name;
        t.manifest_size = result.types[k].manifest->size();
        stats.types.push_back(t);
    }
    stats.method = scene.render.method;
    if (job.plan) detail::scanline_stats(*job.plan, stats);
    for (const detail::TileStats& tile : job.tile_stats) {
        stats.camera_rays += tile.rays;
        stats.surface_hits += tile.hits;
        stats.fragments += tile.fragments;
        stats.outline_pixels += tile.outline_pixels;
        for (std::size_t k = 0; k < type_count; ++k) {
            TypeStats& t = stats.types[k];
            t.max_ids = std::max(t.max_ids, tile.types[k].max_ids);
            t.pixels_with_drops += tile.types[k].pixels_with_drops;
            t.dropped_coverage += tile.types[k].dropped_coverage;
            t.max_dropped = std::max(t.max_dropped, tile.types[k].max_dropped);
        }
    }
    return stats;
}

}  // namespace

RenderResult render(const Scene& input, const RenderOptions& options, int threads_asked) {
    check(input);
    const auto start = std::chrono::steady_clock::now();
    const Box data = input.data_window();
    // The scanline method renders polygons: spheres and discs become meshes first, and that
    // tessellation is the scene it renders exactly.
    std::optional<Scene> tessellated_scene;
    if (input.render.method == RenderMethod::Scanline) tessellated_scene = tessellated(input, false);
    const Scene& scene = tessellated_scene ? *tessellated_scene : input;

    RenderResult result;
    result.beauty = FloatImage(data, scene.display_window(), {"R", "G", "B", "A"});
    Job job(scene, options, result);
    name_objects(scene, job);
    if (options.keep_full_coverage)
        result.full_coverage.assign(scene.render.types.size(), std::vector<std::vector<IdCoverage>>(
                                                                   data.width() * std::size_t(data.height())));
    job.tiles = split_tiles(data, scene.render.tile_size);
    job.tile_stats.resize(job.tiles.size());
    // Pixel q's samples lie in [q, q + 1); they reach pixel p when |s - (p + ½)| <= r.
    job.margin = int(std::floor(filter_radius(scene.render.filter) + 0.5));
    if (scene.render.method == RenderMethod::Scanline)
        job.plan = detail::make_scanline_plan(job, threads_asked);
    else
        job.tracer = std::make_unique<Tracer>(scene);

    const int threads = render_tiles(scene, options, job, threads_asked);
    for (std::size_t k = 0; k < scene.render.types.size(); ++k)
        result.types.push_back(make_loaded_type(scene.render.types[k].name, std::move(job.ranks[k]),
                                                std::move(job.manifests[k])));
    result.stats = sum_stats(scene, job, result, threads);
    if (tessellated_scene) result.stats.chordal_error = max_chordal_error(input);
    result.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

std::vector<std::pair<std::string, std::string>> stats_attributes(const RenderStats& stats) {
    std::vector<std::pair<std::string, std::string>> a = {
        {"render/resolution", fmt::format("{}x{}", stats.width, stats.height)},
        {"render/method", stats.method == RenderMethod::Scanline ? "scanline" : "raycast"},
        {"render/samples", describe_samples(stats)},
        {"render/filter", stats.filter},
        {"render/ranks", fmt::format("{}", stats.ranks)},
        {"render/background", stats.background == Background::Explicit ? "explicit" : "omit"},
        {"render/threads", fmt::format("{}", stats.threads)},
        {"render/seconds", fmt::format("{:.3f}", stats.seconds)},
    };
    if (stats.method == RenderMethod::Scanline) {
        a.emplace_back("render/instants", fmt::format("{}", stats.instants));
        a.emplace_back("render/polygons", fmt::format("{}", stats.polygons));
        a.emplace_back("render/fragments", fmt::format("{}", stats.fragments));
        a.emplace_back("render/outlinePixels", fmt::format("{}", stats.outline_pixels));
        a.emplace_back("render/chordalError", fmt::format("{:.6g}", stats.chordal_error));
    } else {
        a.emplace_back("render/cameraRays", fmt::format("{}", stats.camera_rays));
        a.emplace_back("render/surfaceHits", fmt::format("{}", stats.surface_hits));
    }
    for (const TypeStats& t : stats.types) {
        const std::string base = "render/" + t.name + "/";
        a.emplace_back(base + "maxIdsInPixel", fmt::format("{}", t.max_ids));
        a.emplace_back(base + "pixelsWithDrops", fmt::format("{}", t.pixels_with_drops));
        a.emplace_back(base + "droppedCoverage", fmt::format("{:.9g}", t.dropped_coverage));
        a.emplace_back(base + "maxDroppedCoverage", fmt::format("{:.9g}", t.max_dropped));
    }
    return a;
}

std::string describe_samples(const RenderStats& stats) {
    if (stats.method == RenderMethod::Raycast) return fmt::format("{}x{}", stats.strata, stats.strata);
    if (stats.instants == 1) return "exact";
    return fmt::format("exact in space, {}x{} in time and lens", stats.strata, stats.strata);
}

std::string format_stats(const RenderStats& stats) {
    const Box& d = stats.data_window;
    std::string text = fmt::format("{}x{}, data window {},{} to {},{}; ", stats.width, stats.height, d.xmin,
                                   d.ymin, d.xmax, d.ymax);
    if (stats.method == RenderMethod::Scanline) {
        text += stats.instants == 1
                    ? std::string("scanline, exact coverage")
                    : fmt::format("scanline, exact in space, {} time and lens samples ({}x{})", stats.instants,
                                  stats.strata, stats.strata);
    } else {
        text += fmt::format("ray cast, {}x{} samples per pixel", stats.strata, stats.strata);
    }
    text += fmt::format(", {} filter, {} ranks, background {}\n", stats.filter, stats.ranks,
                        stats.background == Background::Explicit ? "explicit" : "omitted");
    if (stats.method == RenderMethod::Scanline)
        text += fmt::format("{} polygons (spheres and discs within {:.3g} pixel), {} visible fragments, ",
                            stats.polygons, stats.chordal_error, stats.fragments);
    else
        text += fmt::format("{} camera rays, {} surface hits, ", stats.camera_rays, stats.surface_hits);
    text += fmt::format("{} threads, {:.3f} s\n", stats.threads, stats.seconds);
    for (const TypeStats& t : stats.types)
        text += fmt::format(
            "{}: {} names, up to {} IDs in a pixel; dropped coverage {:.6g} over "
            "{} pixels (at most {:.6g} in one)\n",
            t.name, t.manifest_size, t.max_ids, t.dropped_coverage, t.pixels_with_drops,
            t.max_dropped);
    return text;
}

void write_render(const std::filesystem::path& path, const Scene& scene,
                  const RenderResult& result, int threads) {
    CryptomatteWriteOptions options = scene.output;
    options.inputs.insert(options.inputs.end(), scene.inputs.begin(), scene.inputs.end());
    const auto stats = stats_attributes(result.stats);
    options.attributes.insert(options.attributes.end(), stats.begin(), stats.end());
    write_cryptomatte_exr(path, result.types, &result.beauty, options, threads);
}

}  // namespace cryptomatte::render
