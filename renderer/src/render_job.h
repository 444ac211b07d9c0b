// What the two rendering methods share (internal): the job every tile reads, a worker's
// scratch accumulators, and the normalisation of a tile's sums into the output. A method
// fills Scratch's sums for one tile's pixels; finish_tile turns them into beauty and ranks.
#pragma once

#include <cryptomatte/render/camera.h>
#include <cryptomatte/render/ranking.h>
#include <cryptomatte/render/render.h>
#include <cryptomatte/render/tracer.h>

#include <memory>
#include <vector>

namespace cryptomatte::render::detail {

// What one camera sample (ray caster) or one visible piece of a pixel (scanline) saw:
// premultiplied colour, alpha, and each visible surface's share α_i · Π_{j<i}(1 − α_j) of it;
// the remainder T is the background's.
struct SampleValue {
    Vec3 colour;
    double alpha = 0.0;
    double transmittance = 1.0;
    double held = 0.0;  // the holdouts' share, the background's with the remainder
    struct Share {
        std::uint32_t object;
        double fraction;
    };
    std::vector<Share> shares;
};

struct TileStats {
    std::size_t rays = 0;       // ray caster: camera rays traced
    std::size_t hits = 0;       // ray caster: surface hits
    std::size_t fragments = 0;  // scanline: visible pieces of pixels integrated
    std::size_t outline_pixels = 0;  // scanline: pixels an opaque sphere's outline settled
    std::vector<TypeStats> types;
};

class ScanlinePlan;

// What the workers share, read-only but for the output planes (each tile writes its own
// pixels) and the per-tile stats (each tile its own slot).
struct Job {
    Job(const Scene& s, const RenderOptions& o, RenderResult& r)
        : scene(s),
          options(o),
          camera(s.camera),
          light(normalize(s.light.direction)),
          type_count(s.render.types.size()),
          result(r) {}

    const Scene& scene;  // tessellated, for the scanline method
    const RenderOptions& options;
    CameraRays camera;
    std::unique_ptr<Tracer> tracer;       // the ray caster's
    std::shared_ptr<ScanlinePlan> plan;   // the scanline method's
    Vec3 light;
    std::size_t type_count = 0;
    std::vector<Id> ids;        // [object * type_count + type]
    std::vector<char> holdout;  // [object]
    // [type]: the manifests, and the ranks the tiles write; then moved into result.types.
    std::vector<Manifest> manifests;
    std::vector<RankImage> ranks;
    std::vector<Box> tiles;
    int margin = 0;
    RenderResult& result;
    std::vector<TileStats> tile_stats;
};

// One worker's scratch space, reused from tile to tile so the hot loop does not allocate.
struct Scratch {
    std::vector<double> rgba;     // 4 per pixel
    std::vector<double> weight;   // filter weight per pixel: the denominator of every coverage
    std::vector<IdWeights> maps;  // [pixel * type_count + type]
    std::vector<Hit> hits;
    SampleValue sample;
    std::shared_ptr<void> method;  // the method's own scratch
};

// Zeroes the sums for `tile`'s pixels.
void start_tile(const Job& job, const Box& tile, Scratch& s);

// Adds one sample's or piece's value with filter weight `weight` to tile pixel `p`.
inline void accumulate(const Job& job, const SampleValue& v, double weight, std::size_t p, Scratch& s) {
    const std::size_t types = job.type_count;
    double* rgba = &s.rgba[4 * p];
    rgba[0] += weight * v.colour.x;
    rgba[1] += weight * v.colour.y;
    rgba[2] += weight * v.colour.z;
    rgba[3] += weight * v.alpha;
    s.weight[p] += weight;
    const bool explicit_background = job.scene.render.background == Background::Explicit;
    for (std::size_t k = 0; k < types; ++k) {
        IdWeights& map = s.maps[p * types + k];
        for (const SampleValue::Share& share : v.shares)
            map.add(job.ids[share.object * types + k], weight * share.fraction);
        if (explicit_background && v.transmittance + v.held > 0.0)
            map.add(kBackgroundId, weight * (v.transmittance + v.held));
    }
}

// Normalises the tile's sums by the total weight into the beauty and the ranks, and counts
// its stats.
void finish_tile(Job& job, std::size_t tile_index, Scratch& s);

// The scanline method (scanline.cpp): the plan is made once per render, before the tiles.
std::shared_ptr<ScanlinePlan> make_scanline_plan(const Job& job, int threads);
void render_scanline_tile(Job& job, std::size_t tile_index, Scratch& s);
// Stats the plan knows: instants rendered and polygons made.
void scanline_stats(const ScanlinePlan& plan, RenderStats& stats);

}  // namespace cryptomatte::render::detail
