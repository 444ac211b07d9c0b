// The renderer against answers known in closed form (INTEROP.md's analytic expectations),
// with tolerances derived from the sample count; invariants every render must keep; the
// same output at any thread count or tile size; and the round trip through core's decoder.
#include "analytic_scene.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/file.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/render/render.h>
#include <cryptomatte/render/scene_json.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstring>
#include <numbers>

using namespace cryptomatte;
using namespace cryptomatte::render;
using namespace cryptomatte::render::analytic;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = fs::path(CRYPTOMATTE_SOURCE_DIR) / "samples/scenes";

// A bound on the standard deviation of a pixel's coverage under n × n jittered sampling
// when the pixel's edges run along stratum boundaries, so that only the kernel's weights vary.
// A sample jittered uniformly in a stratum of side h = 1/n sees a weight of variance about
// |∇k|²h²/12 ≤ L²h²/12 (L the kernel's Lipschitz constant), over A·n² strata (A the support's
// area). Where the kernel jumps by J along a border of length P not on stratum boundaries,
// about √2·P·n strata hold a weight of 0 or J: variance ≤ J²/4. The total weight is about
// n²·I (I the kernel's integral), and numerator and denominator both vary:
//   σ ≤ 1.5 · sqrt(A·L²/12 + √2·P·n·J²/4) / (n²·I).
double coverage_sigma(const Filter& f, int n) {
    double area = 0, lipschitz = 0, perimeter = 0, jump = 0;
    if (const auto* box = std::get_if<BoxFilter>(&f)) {
        area = box->width * box->width;
        // The box's border lies at pixel centre ± width/2: on stratum boundaries when
        // (1/2 ± width/2)·n is whole, and then nothing is random at all.
        const double border = (0.5 + 0.5 * box->width) * n;
        if (border != std::floor(border)) {
            perimeter = 4 * box->width;
            jump = 1.0;
        }
    } else if (const auto* tri = std::get_if<TriangleFilter>(&f)) {
        area = tri->width * tri->width;
        lipschitz = std::sqrt(2.0) / tri->radius();
    } else if (const auto* g = std::get_if<GaussianFilter>(&f)) {
        const double r = g->radius();
        area = std::numbers::pi * r * r;
        lipschitz = 2.0 / r * std::exp(-0.5);
        perimeter = 2 * std::numbers::pi * r;
        jump = std::exp(-2.0);
    } else {
        const auto& bh = std::get<BlackmanHarrisFilter>(f);
        area = 4 * bh.width * bh.width;
        lipschitz =
            std::sqrt(2.0) * std::numbers::pi / bh.width * (0.48829 + 2 * 0.14128 + 3 * 0.01168);
        perimeter = 8 * bh.width;
        jump = bh.evaluate(bh.width, 0.0);
    }
    const double variance =
        area * lipschitz * lipschitz / 12 + std::sqrt(2.0) * perimeter * n * jump * jump / 4;
    return 1.5 * std::sqrt(variance) / (double(n) * n * filter_integral(f));
}

// Latin-hypercube-like sampling is never much worse than independent sampling (Owen), so a
// Bernoulli's σ over N samples bounds a coverage that depends on time or the lens.
double bernoulli_sigma(double p, int n) { return std::sqrt(p * (1 - p) / (double(n) * n - 1)); }

std::vector<Filter> symmetric_filters() {
    return {BoxFilter{1.0}, BoxFilter{2.0}, TriangleFilter{2.0}, GaussianFilter{2.0},
            BlackmanHarrisFilter{1.5}};
}

void expect_identical(const RenderResult& a, const RenderResult& b) {
    ASSERT_EQ(a.beauty.pixels.size(), b.beauty.pixels.size());
    EXPECT_EQ(std::memcmp(a.beauty.pixels.data(), b.beauty.pixels.data(),
                          a.beauty.pixels.size() * sizeof(float)),
              0);
    ASSERT_EQ(a.types.size(), b.types.size());
    for (std::size_t k = 0; k < a.types.size(); ++k) {
        ASSERT_EQ(a.types[k].ranks->planes().size(), b.types[k].ranks->planes().size());
        EXPECT_EQ(std::memcmp(a.types[k].ranks->planes().data(), b.types[k].ranks->planes().data(),
                              a.types[k].ranks->planes().size() * sizeof(float)),
                  0)
            << a.types[k].name;
    }
}

Scene small_sample(const std::string& name, int width, int height, int n) {
    Scene s = load_scene(kScenes / name);
    s.camera.width = width;
    s.camera.height = height;
    s.render.samples = n;
    s.render.crop.reset();
    return s;
}

}  // namespace

TEST(Analytic, StraightEdgeThroughAPixelCentreGivesHalf) {
    for (const Filter& filter : symmetric_filters()) {
        const int n = std::holds_alternative<BoxFilter>(filter) ? 8 : 32;
        Scene s = flat_scene(9, 1, n, filter);
        // Everything left of film x = 4.5, the centre of pixel 4.
        add_rect(s, "left", add_material(s, "m", 1.0), -200, -200, 4.5, 200, 4.5);
        const RenderResult r = render_full(s);
        const double tolerance = 5 * coverage_sigma(filter, n);
        SCOPED_TRACE(
            fmt::format("{}, {}x{} samples, tolerance {:.2g}", describe(filter), n, n, tolerance));
        // 1e-7: float rounding, where nothing is random (a box whose border is on the strata).
        EXPECT_NEAR(coverage(r, "left", 4, 0), 0.5, std::max(tolerance, 1e-7));
        EXPECT_NEAR(coverage(r, "", 4, 0), 0.5, std::max(tolerance, 1e-7));
        EXPECT_NEAR(r.beauty.at(4, 0, 3), 0.5, std::max(tolerance, 1e-6));  // alpha
    }
}

TEST(Analytic, FullyCoveredPixelIsOne) {
    for (const Filter& filter : symmetric_filters()) {
        SCOPED_TRACE(describe(filter));
        Scene s = flat_scene(8, 8, 4, filter);
        add_rect(s, "wall", add_material(s, "m", 1.0), -100, -100, 100, 100, 4.0);
        const RenderResult r = render_full(s);
        const RankImage& ranks = *r.types[0].ranks;
        EXPECT_EQ(ranks.id_at(3, 5, 0), id_from_name("wall"));
        EXPECT_NEAR(ranks.coverage_at(3, 5, 0), 1.0, 1e-6);
        EXPECT_EQ(ranks.coverage_at(3, 5, 1), 0.0f);
        EXPECT_NEAR(r.beauty.at(3, 5, 3), 1.0, 1e-6);
    }
}

TEST(Analytic, TransparencyOverAnOpaqueObject) {
    Scene s = flat_scene(4, 4, 2, GaussianFilter{2.0});
    add_rect(s, "veil", add_material(s, "veil_mat", 0.3, {1, 0, 0}), -50, -50, 50, 50, 2.0);
    add_rect(s, "wall", add_material(s, "wall_mat", 1.0, {0, 0, 1}), -50, -50, 50, 50, 3.0);
    const RenderResult r = render_full(s);
    const RankImage& ranks = *r.types[0].ranks;
    EXPECT_EQ(ranks.id_at(1, 2, 0), id_from_name("wall"));
    EXPECT_NEAR(ranks.coverage_at(1, 2, 0), 0.7, 1e-6);
    EXPECT_EQ(ranks.id_at(1, 2, 1), id_from_name("veil"));
    EXPECT_NEAR(ranks.coverage_at(1, 2, 1), 0.3, 1e-6);
    EXPECT_EQ(ranks.coverage_at(1, 2, 2), 0.0f);  // no background behind an opaque wall
    // Premultiplied beauty: 0.3 red over 0.7 of blue.
    EXPECT_NEAR(r.beauty.at(1, 2, 0), 0.3, 1e-6);
    EXPECT_NEAR(r.beauty.at(1, 2, 2), 0.7, 1e-6);
    EXPECT_NEAR(r.beauty.at(1, 2, 3), 1.0, 1e-6);
}

TEST(Analytic, TwoTransparentLayersOverTheBackground) {
    for (Background background : {Background::Explicit, Background::Omit}) {
        Scene s = flat_scene(4, 4, 2, GaussianFilter{2.0});
        s.render.background = background;
        add_rect(s, "front", add_material(s, "a", 0.3, {1, 0, 0}), -50, -50, 50, 50, 2.0);
        add_rect(s, "back", add_material(s, "b", 0.7, {0, 1, 0}), -50, -50, 50, 50, 3.0);
        const RenderResult r = render_full(s);
        const RankImage& ranks = *r.types[0].ranks;
        EXPECT_EQ(ranks.id_at(2, 2, 0), id_from_name("back"));
        EXPECT_NEAR(ranks.coverage_at(2, 2, 0), 0.49, 1e-6);
        EXPECT_EQ(ranks.id_at(2, 2, 1), id_from_name("front"));
        EXPECT_NEAR(ranks.coverage_at(2, 2, 1), 0.3, 1e-6);
        if (background == Background::Explicit) {
            EXPECT_EQ(ranks.id_at(2, 2, 2), kBackgroundId);
            EXPECT_NEAR(ranks.coverage_at(2, 2, 2), 0.21, 1e-6);
        } else {
            // Cycles-style: no background rank, so the coverages sum to alpha.
            EXPECT_EQ(ranks.coverage_at(2, 2, 2), 0.0f);
        }
        EXPECT_NEAR(r.beauty.at(2, 2, 0), 0.3, 1e-6);
        EXPECT_NEAR(r.beauty.at(2, 2, 1), 0.49, 1e-6);
        EXPECT_NEAR(r.beauty.at(2, 2, 3), 0.79, 1e-6);  // alpha = 1 - background coverage
    }
}

TEST(Analytic, ThreePlanesAtArnoldsReferenceOpacity) {
    Scene s = flat_scene(4, 4, 2, BlackmanHarrisFilter{1.5});
    const std::size_t m = add_material(s, "plane_mat", 0.538);
    for (int i = 0; i < 3; ++i)
        add_rect(s, fmt::format("plane{}", i), m, -50, -50, 50, 50, 2.0 + i);
    const RenderResult r = render_full(s);
    const double a = 0.538;
    const double expected[] = {a, a * (1 - a), a * (1 - a) * (1 - a)};
    for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(coverage(r, fmt::format("plane{}", i), 1, 1), expected[i], 1e-6);
    EXPECT_NEAR(coverage(r, "plane0", 1, 1), 0.538, 1e-4);
    EXPECT_NEAR(coverage(r, "plane1", 1, 1), 0.2486, 1e-4);
    EXPECT_NEAR(coverage(r, "plane2", 1, 1), 0.1148, 1e-4);
    EXPECT_NEAR(coverage(r, "", 1, 1), 0.0986, 1e-4);
    const RankImage& ranks = *r.types[0].ranks;
    EXPECT_EQ(ranks.id_at(1, 1, 0), id_from_name("plane0"));
    EXPECT_EQ(ranks.id_at(1, 1, 3), kBackgroundId);
}

TEST(Analytic, DiscAreaIsConservedStaticBlurredAndDefocused) {
    // 64 × 64, the disc 20 pixels in radius in the middle: π·400 pixels.
    const double expected = std::numbers::pi * 400.0;
    struct Case {
        const char* what;
        double velocity;  // pixels over the shutter
        double fstop;
    };
    for (const Case c : {Case{"static", 0.0, 0.0}, Case{"motion blur", 16.0, 0.0},
                         Case{"depth of field", 0.0, 0.3}}) {
        SCOPED_TRACE(c.what);
        Scene s = flat_scene(64, 64, 8, BoxFilter{1.0});
        // Small units so that a thin lens of f/0.3 blurs by about 6 pixels: depth 0.32, so
        // 100 pixels per unit; the focus at 0.16 (see docs/renderer.md for the lens model).
        const double depth = 0.32;
        const double unit = depth / 32.0;
        s.camera.fstop = c.fstop;
        s.camera.focus_distance = 0.16;
        Object disc;
        disc.name = "disc";
        disc.material = add_material(s, "m", 1.0);
        disc.shape = Disc{20.0 * unit};
        disc.motion = Motion{Pose{{-0.5 * c.velocity * unit, 0, -depth}, {}, {1, 1, 1}},
                             Pose{{0.5 * c.velocity * unit, 0, -depth}, {}, {1, 1, 1}}};
        s.objects.push_back(disc);
        const RenderResult r = render_full(s);
        const double area = total_coverage(r, "disc");
        EXPECT_NEAR(area, expected, 0.005 * expected);
        EXPECT_NEAR(total_coverage(r, "") + area, 64.0 * 64.0, 1e-6 * 64 * 64);
        if (c.fstop > 0.0) {
            // Defocused: the edge is soft over several pixels.
            EXPECT_GT(coverage(r, "disc", 32 + 21, 32), 0.05);
            EXPECT_LT(coverage(r, "disc", 32 + 18, 32), 0.95);
        }
    }
}

TEST(Analytic, MotionBlurredEdgeUnderABoxFilter) {
    // Pixel 4 covers film x in [4, 5]; the object lies right of an edge at 4 - 0.5 + t over
    // the shutter, so its coverage is 1 - max(0, t - 0.5), which averages to 0.875.
    const int n = 128;
    Scene s = flat_scene(8, 8, n, BoxFilter{1.0});
    s.render.crop = Box{4, 4, 4, 4};
    add_rect(s, "edge", add_material(s, "m", 1.0), 3.5, -100, 103.5, 100, 4.0);
    Object& o = s.objects.back();
    o.motion.close.translate.x += 1.0;  // one pixel (one unit at depth 4) over the shutter
    const RenderResult r = render_full(s);
    EXPECT_NEAR(coverage(r, "edge", 4, 4), 0.875, 4 * bernoulli_sigma(0.875, n));

    // The shutter interval picks part of the motion: [0.5, 1] sees 1 - (t - 0.5) → 0.75,
    // [0, 0.5] sees the pixel always covered.
    s.camera.shutter_open = 0.5;
    EXPECT_NEAR(coverage(render_full(s), "edge", 4, 4), 0.75, 4 * bernoulli_sigma(0.75, n));
    s.camera.shutter_open = 0.0;
    s.camera.shutter_close = 0.5;
    EXPECT_NEAR(coverage(render_full(s), "edge", 4, 4), 1.0, 1e-9);
}

TEST(Analytic, DroppedIdsKeepTheirWeightInTheDenominator) {
    // Eight opaque stripes across one pixel, each exactly an eighth of it, four ranks. The ray
    // caster's 8 × 8 samples give exact ties (8 samples each); exact areas differ in the last
    // bit, which would order them by rounding.
    Scene s = flat_scene(1, 1, 8, BoxFilter{1.0});
    s.render.method = RenderMethod::Raycast;
    s.render.ranks = 4;
    const std::size_t m = add_material(s, "m", 1.0);
    std::vector<Id> ids;
    for (int i = 0; i < 8; ++i) {
        add_rect(s, fmt::format("stripe{}", i), m, i / 8.0, -10, (i + 1) / 8.0, 10, 0.5);
        ids.push_back(id_from_name(fmt::format("stripe{}", i)));
    }
    const RenderResult r = render_full(s);
    std::sort(ids.begin(), ids.end());
    const RankImage& ranks = *r.types[0].ranks;
    for (std::size_t k = 0; k < 4; ++k) {
        // Equal weights: the smaller IDs win, in order.
        EXPECT_EQ(ranks.id_at(0, 0, k), ids[k]);
        EXPECT_EQ(ranks.coverage_at(0, 0, k), 0.125f);
    }
    const TypeStats& stats = r.stats.types[0];
    EXPECT_EQ(stats.max_ids, 8u);
    EXPECT_EQ(stats.pixels_with_drops, 1u);
    EXPECT_DOUBLE_EQ(stats.dropped_coverage, 0.5);
    EXPECT_DOUBLE_EQ(stats.max_dropped, 0.5);
    EXPECT_EQ(r.full_coverage[0][0].size(), 8u);
}

TEST(Invariants, HoldOnEveryBundledScene) {
    for (const char* name :
         {"dof.json", "grass.json", "motion.json", "assets.json", "stress.json"}) {
        SCOPED_TRACE(name);
        Scene s = small_sample(name, 48, 32, 2);
        // Names whose hashes have exponent 0 and 255, fixed before they reach a pixel.
        s.objects.push_back(s.objects.front());
        s.objects.back().name = "obj45";
        s.objects.push_back(s.objects.front());
        s.objects.back().name = "obj520";
        const RenderResult r = render_full(s);
        const RankImage* first = nullptr;
        for (std::size_t k = 0; k < r.types.size(); ++k) {
            const LoadedType& type = r.types[k];
            SCOPED_TRACE(type.name);
            const RankImage& ranks = *type.ranks;
            if (!first) first = &ranks;
            const bool drops = r.stats.types[k].pixels_with_drops > 0;
            for (std::size_t i = 0; i < ranks.plane_size(); ++i) {
                double sum = 0.0;
                for (std::size_t rank = 0; rank < ranks.rank_count(); ++rank) {
                    const Id id = id_from_float(ranks.ids(rank)[i]);
                    const float c = ranks.coverages(rank)[i];
                    sum += c;
                    if (rank > 0) ASSERT_LE(c, ranks.coverages(rank - 1)[i]) << "pixel " << i;
                    if (c == 0.0f) continue;
                    if (id == kBackgroundId) continue;
                    const std::uint32_t exponent = (id >> 23) & 0xff;
                    ASSERT_NE(exponent, 0u);
                    ASSERT_NE(exponent, 255u);
                    ASSERT_TRUE(type.manifest->contains(id)) << format_float_id(id);
                }
                ASSERT_LE(sum, 1.0 + 1e-5);
                if (!drops) ASSERT_NEAR(sum, 1.0, 1e-5) << "pixel " << i;  // explicit background
            }
        }
        EXPECT_TRUE(r.types[0].manifest->find("obj45").has_value());
        EXPECT_EQ(*r.types[0].manifest->find("obj45"), 0x00f34d5cu);
        // Alpha is one minus the background's coverage.
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 48; ++x)
                ASSERT_NEAR(r.beauty.at(x, y, 3), 1.0 - coverage(r, "", x, y), 1e-5);
    }
}

TEST(Determinism, SameOutputAtAnyThreadCountTileSizeAndCrop) {
    Scene s = small_sample("motion.json", 40, 30, 3);
    s.render.tile_size = 16;
    const RenderResult one = render_full(s, 1);
    expect_identical(one, render_full(s, 2));
    expect_identical(one, render_full(s, 3));
    s.render.tile_size = 5;
    expect_identical(one, render_full(s, 2));

    // A crop renders exactly the pixels the whole image has there.
    s.render.crop = Box{7, 4, 30, 21};
    const RenderResult crop = render_full(s, 2);
    for (int y = 4; y <= 21; ++y)
        for (int x = 7; x <= 30; ++x) {
            for (std::size_t c = 0; c < 4; ++c)
                ASSERT_EQ(crop.beauty.at(x, y, c), one.beauty.at(x, y, c));
            for (std::size_t k = 0; k < crop.types.size(); ++k)
                for (std::size_t rank = 0; rank < crop.types[k].ranks->rank_count(); ++rank) {
                    ASSERT_EQ(crop.types[k].ranks->id_at(x, y, rank),
                              one.types[k].ranks->id_at(x, y, rank));
                    ASSERT_EQ(crop.types[k].ranks->coverage_at(x, y, rank),
                              one.types[k].ranks->coverage_at(x, y, rank));
                }
        }
    EXPECT_EQ(crop.stats.pixels, 24u * 18u);
}

TEST(RoundTrip, CoresMatteEqualsTheRenderersCoverage) {
    test::TempDir dir;
    Scene s = small_sample("assets.json", 40, 24, 2);
    s.render.ranks = 16;  // enough that nothing is dropped
    s.render.crop = Box{3, 2, 36, 20};
    const RenderResult r = render_full(s);
    for (const TypeStats& t : r.stats.types) ASSERT_EQ(t.pixels_with_drops, 0u) << t.name;

    int variant = 0;
    for (ChannelSuffixes suffixes : {ChannelSuffixes::UpperLetters, ChannelSuffixes::Words})
        for (bool sidecar : {false, true})
            for (bool multi_part : {false, true}) {
                s.output.suffixes = suffixes;
                s.output.sidecar_manifests = sidecar;
                s.output.multi_part = multi_part;
                s.output.manifest_hex = variant % 2 ? ManifestHex::RawHash : ManifestHex::FloatBits;
                const fs::path path = dir / fmt::format("round{}.exr", variant++);
                write_render(path, s, r);
                const CryptomatteFile file = CryptomatteFile::open(path);
                for (std::size_t k = 0; k < r.types.size(); ++k) {
                    const CryptomatteType& type = file.type(r.types[k].name);
                    ASSERT_EQ(type.data_window, (Box{3, 2, 36, 20}));
                    ASSERT_EQ(type.manifest->size(), r.types[k].manifest->size());
                    for (const ManifestEntry& entry : r.types[k].manifest->entries()) {
                        const FloatImage matte =
                            compute_matte(file, type, IdSet{*type.manifest->find(entry.name)});
                        for (int y = 2; y <= 20; ++y)
                            for (int x = 3; x <= 36; ++x)
                                ASSERT_EQ(matte.at(x, y), float(coverage(r, entry.name, x, y, k)))
                                    << r.types[k].name << " " << entry.name << " at " << x << ","
                                    << y;
                    }
                }
            }
}
