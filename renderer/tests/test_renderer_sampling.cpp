// The renderer's building blocks: filters (properties every kernel must have, as pbrt's
// filter tests check), the stratified sampler, camera rays, Arnold's name rules, the ranking.
#include <cryptomatte/render/camera.h>
#include <cryptomatte/render/filter.h>
#include <cryptomatte/render/names.h>
#include <cryptomatte/render/ranking.h>
#include <cryptomatte/render/sampler.h>
#include <cryptomatte/render/transform.h>

#include <gtest/gtest.h>

#include <random>
#include <set>

using namespace cryptomatte;
using namespace cryptomatte::render;

namespace {

std::vector<Filter> every_filter() {
    return {BoxFilter{1.0},
            BoxFilter{2.5},
            TriangleFilter{2.0},
            TriangleFilter{3.0},
            GaussianFilter{2.0},
            GaussianFilter{3.0},
            BlackmanHarrisFilter{1.5},
            BlackmanHarrisFilter{2.0}};
}

// Midpoint rule on a fine grid over the support.
double numeric_integral(const Filter& f) {
    const double r = filter_radius(f);
    const int steps = 1000;
    const double h = 2.0 * r / steps;
    double sum = 0.0;
    for (int i = 0; i < steps; ++i)
        for (int j = 0; j < steps; ++j)
            sum += filter_evaluate(f, -r + (i + 0.5) * h, -r + (j + 0.5) * h);
    return sum * h * h;
}

}  // namespace

TEST(Filters, ZeroPastTheRadius) {
    std::mt19937 random(7);
    std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi);
    for (const Filter& f : every_filter()) {
        SCOPED_TRACE(describe(f));
        const double r = filter_radius(f);
        for (int i = 0; i < 1000; ++i) {
            const double a = angle(random);
            // Past the radius along either axis (the square support of separable kernels).
            EXPECT_EQ(filter_evaluate(f, r * 1.0001 + i * 0.01, 0.0), 0.0);
            EXPECT_EQ(filter_evaluate(f, 0.0, -r * 1.0001 - i * 0.01), 0.0);
            // Beyond the corners of the square support, in any direction.
            const double rho = r * std::sqrt(2.0) * 1.0001 + i * 0.01;
            EXPECT_EQ(filter_evaluate(f, rho * std::cos(a), rho * std::sin(a)), 0.0);
        }
    }
}

TEST(Filters, SymmetricAndNonNegative) {
    std::mt19937 random(11);
    for (const Filter& f : every_filter()) {
        SCOPED_TRACE(describe(f));
        const double r = filter_radius(f);
        std::uniform_real_distribution<double> offset(-0.999 * r, 0.999 * r);
        for (int i = 0; i < 2000; ++i) {
            const double x = offset(random);
            const double y = offset(random);
            const double k = filter_evaluate(f, x, y);
            EXPECT_GE(k, 0.0);
            EXPECT_DOUBLE_EQ(filter_evaluate(f, -x, y), k);
            EXPECT_DOUBLE_EQ(filter_evaluate(f, x, -y), k);
            EXPECT_DOUBLE_EQ(filter_evaluate(f, -x, -y), k);
        }
        EXPECT_GT(filter_evaluate(f, 0.0, 0.0), 0.0);
    }
}

TEST(Filters, IntegralIsPositiveAndMatchesTheClosedForm) {
    for (const Filter& f : every_filter()) {
        SCOPED_TRACE(describe(f));
        EXPECT_GT(filter_integral(f), 0.0);
        EXPECT_NEAR(numeric_integral(f), filter_integral(f), 2e-3 * filter_integral(f));
    }
}

TEST(Filters, ArnoldGaussianAndCyclesBlackmanHarrisValues) {
    const GaussianFilter g{2.0};
    EXPECT_DOUBLE_EQ(g.radius(), 1.0);
    EXPECT_DOUBLE_EQ(g.evaluate(0.0, 0.0), 1.0);
    EXPECT_DOUBLE_EQ(g.evaluate(0.5, 0.0), std::exp(-0.5));
    EXPECT_DOUBLE_EQ(g.evaluate(0.6, 0.8), std::exp(-2.0));  // r² = 1 is still inside
    const BlackmanHarrisFilter bh{1.5};
    EXPECT_DOUBLE_EQ(bh.radius(), 1.5);
    EXPECT_NEAR(bh.evaluate(0.0, 0.0), 1.0, 1e-12);
    EXPECT_NEAR(bh.evaluate(1.5, 0.0), 0.0, 1e-4);  // 0.35875 - 0.48829 + 0.14128 - 0.01168
    EXPECT_EQ(bh.evaluate(1.5001, 0.0), 0.0);
    // The box is half-open, so a sample on a pixel border counts for one pixel only.
    const BoxFilter box{1.0};
    EXPECT_EQ(box.evaluate(-0.5, 0.0), 1.0);
    EXPECT_EQ(box.evaluate(0.5, 0.0), 0.0);
}

TEST(Filters, MakeFilterChecksNamesAndWidths) {
    EXPECT_EQ(describe(make_filter("blackman_harris", default_filter_width("blackman_harris"))),
              "blackman_harris 1.5");
    EXPECT_THROW(make_filter("mitchell", 2.0), Error);
    EXPECT_THROW(make_filter("box", 0.0), Error);
    EXPECT_THROW(make_filter("box", -1.0), Error);
}

TEST(Sampler, EveryStratumOnceInFilmTimeAndLens) {
    for (int n : {1, 3, 4, 7}) {
        PixelSampler sampler(n, 5);
        sampler.start_pixel(13, -2);
        std::set<int> film, time, lens;
        for (int i = 0; i < sampler.count(); ++i) {
            const CameraSample s = sampler.sample(i);
            ASSERT_GE(s.film_x, 13.0);
            ASSERT_LT(s.film_x, 14.0);
            ASSERT_GE(s.film_y, -2.0);
            ASSERT_LT(s.film_y, -1.0);
            film.insert(int((s.film_x - 13.0) * n) + n * int((s.film_y + 2.0) * n));
            time.insert(int(s.time * n * n));
            lens.insert(int(s.lens_u * n) + n * int(s.lens_v * n));
        }
        EXPECT_EQ(film.size(), std::size_t(n * n));
        EXPECT_EQ(time.size(), std::size_t(n * n));
        EXPECT_EQ(lens.size(), std::size_t(n * n));
    }
}

TEST(Sampler, DeterministicPerPixelAndDecorrelated) {
    PixelSampler a(4, 1), b(4, 1), c(4, 2);
    a.start_pixel(10, 20);
    b.start_pixel(3, 3);  // another pixel first must not matter
    b.start_pixel(10, 20);
    c.start_pixel(10, 20);
    double film_time = 0.0;
    for (int i = 0; i < 16; ++i) {
        EXPECT_EQ(a.sample(i).film_x, b.sample(i).film_x);
        EXPECT_EQ(a.sample(i).time, b.sample(i).time);
        EXPECT_EQ(a.sample(i).lens_v, b.sample(i).lens_v);
        EXPECT_NE(a.sample(i).film_x, c.sample(i).film_x);  // the seed matters
        film_time += (a.sample(i).film_x - 10.5) * (a.sample(i).time - 0.5);
    }
    // Time is not a function of the film position (that would smear motion into lines).
    std::set<int> time_order;
    PixelSampler d(4, 0);
    for (int x = 0; x < 8; ++x) {
        d.start_pixel(x, 0);
        time_order.insert(int(d.sample(0).time * 16));
    }
    EXPECT_GT(time_order.size(), 3u);
    EXPECT_LT(std::abs(film_time / 16.0), 0.08);
}

TEST(Camera, PinholeRaysHitTheirPixelAndTheLensStaysInItsDisc) {
    Camera c;
    c.width = 64;
    c.height = 32;
    c.fov = 90.0;
    const CameraRays rays(c);
    EXPECT_DOUBLE_EQ(rays.pixels_per_unit(32.0), 1.0);
    // Through the image centre, straight down -z.
    const Ray centre = rays.generate(CameraSample{32.0, 16.0, 0.5, 0.5, 0.0});
    EXPECT_NEAR(centre.direction.x, 0.0, 1e-15);
    EXPECT_NEAR(centre.direction.y, 0.0, 1e-15);
    EXPECT_DOUBLE_EQ(centre.direction.z, -1.0);
    // Film x 0 is the left edge at tan(45°) = 1.
    EXPECT_NEAR(rays.generate(CameraSample{0.0, 16.0, 0.5, 0.5, 0.0}).direction.x, -1.0, 1e-15);

    c.fstop = 2.0;
    c.focus_distance = 3.0;
    const CameraRays lens(c);
    EXPECT_DOUBLE_EQ(lens.focal_length_mm(), 18.0);  // 36 mm film, 90°
    EXPECT_DOUBLE_EQ(lens.lens_radius(), 0.0045);    // f / (2N), metres
    for (double u : {0.0, 0.3, 0.99})
        for (double v : {0.01, 0.5, 0.97}) {
            const Ray r = lens.generate(CameraSample{10.0, 5.0, u, v, 0.0});
            EXPECT_LE(length(r.origin), lens.lens_radius() * (1 + 1e-12));
            // Every lens position looks at the same point on the focus plane.
            const Ray pin = rays.generate(CameraSample{10.0, 5.0, 0.5, 0.5, 0.0});
            const Vec3 p = r.origin + r.direction * 3.0;
            const Vec3 q = pin.direction * 3.0;
            EXPECT_NEAR(length(p - q), 0.0, 1e-12);
        }
}

TEST(Transform, InverseUndoesThePose) {
    const Pose pose{{1, -2, 3}, {30, -45, 60}, {2, 0.5, -1.5}};
    const Affine to = object_to_world(pose);
    const Affine from = world_to_object(pose);
    const Vec3 p{0.3, -0.7, 1.1};
    const Vec3 back = from.point(to.point(p));
    EXPECT_NEAR(length(back - p), 0.0, 1e-12);
    // Rotating X first: 90° about X takes +y to +z, then 90° about Z keeps +z.
    const Affine r = object_to_world(Pose{{}, {90, 0, 90}, {1, 1, 1}});
    EXPECT_NEAR(length(r.vector({0, 1, 0}) - Vec3{0, 0, 1}), 0.0, 1e-12);
}

TEST(Transform, MotionBoundsHoldEveryInstant) {
    const Motion motion{Pose{{0, 0, 0}, {0, 0, 0}, {1, 1, 1}},
                        Pose{{4, 1, 0}, {0, 170, 90}, {2, 1, 1}}};
    Bounds3 object;
    object.extend(Vec3{-1, -0.5, -0.25});
    object.extend(Vec3{1, 0.5, 0.25});
    const Bounds3 world = motion_bounds(motion, object);
    for (int i = 0; i <= 100; ++i) {
        const Affine m = object_to_world(motion.at(i / 100.0));
        for (int c = 0; c < 8; ++c) {
            const Vec3 p = m.point(object.corner(c));
            for (int axis = 0; axis < 3; ++axis) {
                EXPECT_GE(p[axis], world.lo[axis] - 1e-12);
                EXPECT_LE(p[axis], world.hi[axis] + 1e-12);
            }
        }
    }
}

TEST(Names, ArnoldRules) {
    EXPECT_EQ(object_name("ns:obj"), "obj");
    EXPECT_EQ(asset_name("ns:obj"), "ns");
    EXPECT_EQ(object_name("ns1:ns2:obj"), "ns2:obj");
    EXPECT_EQ(asset_name("ns1:ns2:obj"), "ns1");
    EXPECT_EQ(object_name("/a/b/c"), "c");
    EXPECT_EQ(asset_name("/a/b/c"), "/a/b");
    EXPECT_EQ(object_name("plain"), "plain");
    EXPECT_EQ(asset_name("plain"), "default");
    EXPECT_EQ(asset_name("/top"), "default");
    EXPECT_EQ(material_name("ns:mat"), "mat");
    EXPECT_EQ(material_name("/hier/mat|surface"), "mat");
    EXPECT_EQ(material_name("plain_mat"), "plain_mat");
    EXPECT_EQ(name_for(NameRule::Material, "ns:obj", "lib:gold"), "gold");
    EXPECT_EQ(name_for(NameRule::Asset, "ns:obj", "lib:gold"), "ns");
}

TEST(Ranking, SortedByWeightTiesToTheSmallerIdDroppedKeptInTheDenominator) {
    IdWeights map;
    map.add(30, 1.0);
    map.add(10, 2.0);
    map.add(20, 1.0);
    map.add(30, 1.0);  // 30 now has 2.0, tied with 10
    map.add(40, 0.5);
    map.add(kBackgroundId, 0.5);
    RankImage out(Box{0, 0, 0, 0}, Box{0, 0, 0, 0}, 3);
    const double dropped = write_ranks(map.entries(), 6.0, true, out, 0);
    EXPECT_EQ(out.id_at(0, 0, 0), 10u);
    EXPECT_EQ(out.id_at(0, 0, 1), 30u);
    EXPECT_EQ(out.id_at(0, 0, 2), 20u);
    EXPECT_FLOAT_EQ(out.coverage_at(0, 0, 0), 2.0f / 6.0f);
    EXPECT_FLOAT_EQ(out.coverage_at(0, 0, 2), 1.0f / 6.0f);
    EXPECT_DOUBLE_EQ(dropped, 1.0 / 6.0);  // 40 and the background, still in the total

    RankImage empty(Box{0, 0, 0, 0}, Box{0, 0, 0, 0}, 2);
    std::vector<IdWeight> none;
    write_ranks(none, 0.0, true, empty, 0);
    EXPECT_EQ(empty.id_at(0, 0, 0), kBackgroundId);
    EXPECT_EQ(empty.coverage_at(0, 0, 0), 1.0f);  // Arnold's empty pixel
    RankImage omitted(Box{0, 0, 0, 0}, Box{0, 0, 0, 0}, 2);
    write_ranks(none, 0.0, false, omitted, 0);
    EXPECT_EQ(omitted.coverage_at(0, 0, 0), 0.0f);
}
