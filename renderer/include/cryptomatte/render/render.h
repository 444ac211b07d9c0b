// Rendering a scene, by one of two methods (RenderSettings::method), over tiles on every core;
// the result does not depend on the thread count or the tile size.
//  - scanline (the default): each pixel's exact visible area of every polygon, weighed by the
//    filter's integral over it (scanline.cpp, docs/renderer.md);
//  - raycast: stratified samples per pixel, traced front to back through transparent surfaces
//    and splatted with the filter: an independent second algorithm, for cross-checks.
// Both give the beauty and each type's ID→weight maps with one filter.
#pragma once

#include <cryptomatte/image.h>
#include <cryptomatte/render/scene.h>
#include <cryptomatte/writer.h>

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace cryptomatte::render {

struct TypeStats {
    std::string name;
    std::size_t manifest_size = 0;
    std::size_t max_ids = 0;  // most distinct IDs in one pixel (ID 0 too, when explicit)
    std::size_t pixels_with_drops = 0;  // pixels with more IDs than ranks
    double dropped_coverage = 0.0;      // coverage left out of the ranks, summed over pixels
    double max_dropped = 0.0;           // the most left out of one pixel
};

struct RenderStats {
    RenderMethod method = RenderMethod::Scanline;
    int width = 0;
    int height = 0;
    Box data_window;
    int strata = 0;  // n: n × n samples per pixel (ray caster), or of time and lens (scanline)
    std::string filter;
    int ranks = 0;
    Background background = Background::Explicit;
    int threads = 0;
    std::size_t pixels = 0;
    std::size_t camera_rays = 0;  // ray caster: the samples traced, with those shared between tiles
    std::size_t surface_hits = 0;
    std::size_t instants = 0;     // scanline: exact renders averaged (time × lens samples, or 1)
    std::size_t polygons = 0;     // scanline: polygons projected, over every instant
    std::size_t fragments = 0;    // scanline: visible pieces of pixels integrated, with the margins
    // scanline: per pass and sphere, the pixels (with the margins) where an opaque sphere apart in
    // depth from all else there stood in for its polygons by its outline (the fast path; it
    // declines where another polygon's depth overlaps the sphere's)
    std::size_t outline_pixels = 0;
    double chordal_error = 0.0;   // scanline: the largest chordal error of a tessellation, pixels
    double seconds = 0.0;  // wall time of the render, without reading or writing
    std::vector<TypeStats> types;
};

struct RenderOptions {
    // Called about ten times a second with the fraction of tiles done, one call at a time,
    // from whichever thread finished a tile; last with 1.0 on the calling thread.
    std::function<void(double)> progress;
    // Keep each pixel's whole ranking, not only the top N: for checking what the ranks drop.
    bool keep_full_coverage = false;
};

struct IdCoverage {
    Id id = 0;
    double coverage = 0.0;
};

struct RenderResult {
    FloatImage beauty;                     // R, G, B, A, premultiplied, over the data window
    std::vector<LoadedType> types;         // one per scene type, with its manifest
    RenderStats stats;
    // [type][pixel index in the data window, row-major], sorted, when keep_full_coverage.
    std::vector<std::vector<std::vector<IdCoverage>>> full_coverage;
};

// Throws Error for settings that cannot be rendered. Renders on at most `threads` threads of
// core's pool (0: every core), with the same pixels at any count.
RenderResult render(const Scene& scene, const RenderOptions& options = {}, int threads = 0);

// The stats as "render/..." string attributes for the EXR header.
std::vector<std::pair<std::string, std::string>> stats_attributes(const RenderStats& stats);
// "4x4" (ray caster), "exact", or "exact in space, 4x4 in time and lens".
std::string describe_samples(const RenderStats& stats);
// The stats as lines for a person.
std::string format_stats(const RenderStats& stats);

// Writes `result` with the scene's output variants; the scene's input files are never
// overwritten. Atomic (see write_cryptomatte_exr).
void write_render(const std::filesystem::path& path, const Scene& scene,
                  const RenderResult& result, int threads = 0);

}  // namespace cryptomatte::render
