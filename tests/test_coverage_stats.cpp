// Per-ID figures of a frame (cryptomatte/coverage_stats.h): pixels, area, top-rank pixels and
// box, checked on hand-made ranks and, on the bundled samples, against the mattes and an
// independent count from the ranks.
#include "support/fixtures.h"
#include "support/ranked_sample.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/coverage_stats.h>
#include <cryptomatte/file.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/rank_image.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <vector>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

// The figures counted the plain way, from ranks in memory: for testing the one-pass tally.
std::map<Id, IdFigures> counted(const RankImage& ranks) {
    std::map<Id, IdFigures> out;
    const Box& w = ranks.window();
    std::vector<std::pair<Id, double>> here;  // this pixel's IDs and their summed coverage
    for (int y = w.ymin; y <= w.ymax; ++y)
        for (int x = w.xmin; x <= w.xmax; ++x) {
            here.clear();
            for (std::size_t r = 0; r < ranks.rank_count(); ++r) {
                const Id id = ranks.id_at(x, y, r);
                const float coverage = ranks.coverage_at(x, y, r);
                if (id == kBackgroundId || coverage == 0.0f) continue;
                auto it = std::find_if(here.begin(), here.end(), [id](const auto& h) { return h.first == id; });
                if (it == here.end()) here.emplace_back(id, coverage);
                else it->second += coverage;
            }
            std::sort(here.begin(), here.end());  // by ID: a tie keeps the smaller
            Id top = kBackgroundId;
            double best = -1.0;
            for (const auto& [id, coverage] : here) {
                IdFigures& f = out[id];
                f.id = id;
                ++f.pixels;
                f.area += coverage;
                f.box = f.box.united(Box{x, y, x, y});
                if (coverage > best) top = id, best = coverage;
            }
            if (top != kBackgroundId) ++out[top].top_pixels;
        }
    return out;
}

}  // namespace

TEST(CoverageStats, HandMadeRanks) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(write_ranked_sample(dir));
    const CryptomatteType& type = file.type("");
    const CoverageStats stats = coverage_stats(file, type);
    EXPECT_EQ(stats.region, (Box{0, 0, 7, 5}));
    ASSERT_EQ(stats.ids.size(), 3u);
    const IdFigures* a = stats.find(kA);
    const IdFigures* b = stats.find(kB);
    const IdFigures* c = stats.find(kC);
    ASSERT_TRUE(a && b && c);
    EXPECT_EQ(stats.find(kBackgroundId), nullptr);
    EXPECT_EQ(stats.find(id_from_name("d")), nullptr);
    // a: rows 0 to 3 (not row 5, where its coverage is 0).
    EXPECT_EQ(a->pixels, 32u);
    EXPECT_NEAR(a->area, 8 * (0.4 + 0.5 + 0.3 + 0.5), 1e-6);
    const std::size_t a_ties = kA < kB ? 8u : 0u;
    EXPECT_EQ(a->top_pixels, 8u + 8u + a_ties);  // rows 2 and 3, and row 1 if a is the smaller ID
    EXPECT_EQ(a->box, (Box{0, 0, 7, 3}));
    // b: rows 0 and 1; its two ranks in row 0 count once as a pixel, summed as coverage.
    EXPECT_EQ(b->pixels, 16u);
    EXPECT_NEAR(b->area, 8 * (0.6 + 0.5), 1e-6);
    EXPECT_EQ(b->top_pixels, 8u + (8u - a_ties));
    EXPECT_EQ(b->box, (Box{0, 0, 7, 1}));
    EXPECT_EQ(c->pixels, 4u);
    EXPECT_DOUBLE_EQ(c->area, 4.0);
    EXPECT_EQ(c->top_pixels, 4u);
    EXPECT_EQ(c->box, (Box{0, 4, 3, 4}));
    // Sorted by ID.
    EXPECT_TRUE(std::is_sorted(stats.ids.begin(), stats.ids.end(),
                               [](const IdFigures& x, const IdFigures& y) { return x.id < y.id; }));
}

TEST(CoverageStats, ARegionAndRanksInMemory) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(write_ranked_sample(dir));
    const CryptomatteType& type = file.type("");
    const CoverageStats part = coverage_stats(file, type, Box{0, 3, 1, 4});
    EXPECT_EQ(part.region, (Box{0, 3, 1, 4}));
    ASSERT_EQ(part.ids.size(), 2u);
    EXPECT_EQ(part.find(kA)->pixels, 2u);
    EXPECT_EQ(part.find(kC)->box, (Box{0, 4, 1, 4}));
    // Outside the data window: nothing.
    EXPECT_TRUE(coverage_stats(file, type, Box{100, 100, 110, 110}).ids.empty());
    // From the ranks in memory, the same figures.
    const RankImage ranks = read_ranks(file, type);
    const CoverageStats held = coverage_stats(ranks, Box{0, 3, 1, 4}, 2);
    ASSERT_EQ(held.ids.size(), part.ids.size());
    for (std::size_t i = 0; i < held.ids.size(); ++i) {
        EXPECT_EQ(held.ids[i].id, part.ids[i].id);
        EXPECT_EQ(held.ids[i].pixels, part.ids[i].pixels);
        EXPECT_EQ(held.ids[i].top_pixels, part.ids[i].top_pixels);
        EXPECT_EQ(held.ids[i].box, part.ids[i].box);
        EXPECT_DOUBLE_EQ(held.ids[i].area, part.ids[i].area);
    }
}

TEST(CoverageStats, BundledSamplesAgreeWithMattesAndAnIndependentCount) {
    for (const std::string& path : {kCornell, kMulti, kSpecial}) {
        const CryptomatteFile file = CryptomatteFile::open(path);
        for (const CryptomatteType& type : file.types()) {
            if (!type.usable()) continue;
            const RankImage ranks = read_ranks(file, type, type.data_window);
            const std::map<Id, IdFigures> expected = counted(ranks);
            for (const int threads : {1, 2, 3}) {
                const CoverageStats stats = coverage_stats(file, type, type.data_window, threads);
                ASSERT_EQ(stats.ids.size(), expected.size()) << path << " " << type.name();
                for (const IdFigures& f : stats.ids) {
                    const IdFigures& e = expected.at(f.id);
                    EXPECT_EQ(f.pixels, e.pixels) << path << " " << id_to_hex(f.id);
                    EXPECT_EQ(f.top_pixels, e.top_pixels) << path << " " << id_to_hex(f.id);
                    EXPECT_EQ(f.box, e.box) << path << " " << id_to_hex(f.id);
                    EXPECT_NEAR(f.area, e.area, 1e-6 * std::max(1.0, e.area)) << path << " " << id_to_hex(f.id);
                }
            }
            // Each named ID's area is the sum of its matte (every matte in one pass).
            const CoverageStats stats = coverage_stats(file, type, type.data_window);
            std::vector<IdSet> sets;
            for (const ManifestEntry& entry : type.manifest->entries()) sets.push_back({entry.id});
            const FloatImage mattes = compute_mattes(file, type, sets, {}, {}, type.data_window);
            for (std::size_t i = 0; i < sets.size(); ++i) {
                const IdFigures* f = stats.find(*sets[i].begin());
                EXPECT_NEAR(f ? f->area : 0.0, mattes.sum(i), 1e-6 * std::max(1.0, mattes.sum(i)))
                    << path << " " << type.manifest->entries()[i].name;
            }
        }
    }
}

TEST(CoverageStats, KnownFiguresOfTheCornellBox) {
    const CryptomatteFile file = CryptomatteFile::open(kCornell);
    const CryptomatteType& type = file.type("");
    const CoverageStats stats = coverage_stats(file, type);
    const IdFigures* asterisk = stats.find(*type.manifest->find("has_*_asterisk"));
    ASSERT_NE(asterisk, nullptr);
    // INTEROP.md's known sum of this name's matte.
    EXPECT_NEAR(asterisk->area, 37868.6224, 1e-3);
    EXPECT_GE(asterisk->pixels, asterisk->top_pixels);
    EXPECT_GT(asterisk->top_pixels, 37000u);
}
