// Label maps (cryptomatte/labels.h): each pixel's dominant ID by coverage summed over ranks,
// never rank 0 alone; the background competes as ID 0; ties to the smaller ID.
#include "support/fixtures.h"
#include "support/ranked_sample.h"
#include "support/synthetic_exr.h"

#include <cryptomatte/file.h>
#include <cryptomatte/labels.h>
#include <cryptomatte/rank_image.h>

#include <gtest/gtest.h>

using namespace cryptomatte;
using namespace cryptomatte::test;
namespace fs = std::filesystem;

namespace {

Id label_id(const LabelMap& map, int x, int y) {
    const std::uint32_t k = map.at(x, y);
    return k == 0 ? kBackgroundId : map.table.at(k - 1).id;
}

}  // namespace

TEST(DominantId, SumsRanksOfOneIdBeforeComparing) {
    const float ids[] = {id_to_float(kA), id_to_float(kB), id_to_float(kB)};
    const float coverages[] = {0.4f, 0.3f, 0.3f};
    EXPECT_EQ(dominant_id(ids, coverages, 3), kB);
    EXPECT_EQ(dominant_id(ids, coverages, 1), kBackgroundId);  // a 0.4 against the background's 0.6
}

TEST(DominantId, TiesGoToTheSmallerIdAndTheBackgroundIsZero) {
    const Id small = std::min(kA, kB), large = std::max(kA, kB);
    const float ids[] = {id_to_float(large), id_to_float(small)};
    const float halves[] = {0.5f, 0.5f};
    EXPECT_EQ(dominant_id(ids, halves, 2), small);
    const float lone[] = {id_to_float(large)};
    const float half[] = {0.5f};
    EXPECT_EQ(dominant_id(lone, half, 1), kBackgroundId);
    EXPECT_EQ(dominant_id(nullptr, nullptr, 0), kBackgroundId);
}

TEST(DominantId, ReadsRanksAStrideApart) {
    // Planar layout: rank r's ID at r * 4, as a RankImage holds a row.
    const float ids[] = {id_to_float(kA), 0, 0, 0, id_to_float(kC)};
    const float coverages[] = {0.2f, 0, 0, 0, 0.7f};
    EXPECT_EQ(dominant_id(ids, coverages, 2, 4), kC);
}

TEST(Labels, EveryPixelGetsItsDominantIdAndTheTableCountsWhatEachWins) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(write_ranked_sample(dir));
    const CryptomatteType& type = file.type("CryptoObject");
    const LabelMap map = compute_labels(file, type);
    ASSERT_EQ(map.window, (Box{0, 0, 7, 5}));
    ASSERT_EQ(map.labels.size(), 48u);
    for (int x = 0; x < 8; ++x) {
        EXPECT_EQ(label_id(map, x, 0), kB) << x;
        EXPECT_EQ(label_id(map, x, 1), std::min(kA, kB)) << x;
        EXPECT_EQ(label_id(map, x, 2), kBackgroundId) << x;
        EXPECT_EQ(label_id(map, x, 3), kBackgroundId) << x;
        EXPECT_EQ(label_id(map, x, 4), x < 4 ? kC : kBackgroundId) << x;
        EXPECT_EQ(label_id(map, x, 5), kBackgroundId) << x;
    }
    // Ascending IDs; b wins row 0, the smaller of a and b row 1, c half of row 4.
    std::vector<Id> expected{kB, kC};
    expected.push_back(std::min(kA, kB));
    std::sort(expected.begin(), expected.end());
    expected.erase(std::unique(expected.begin(), expected.end()), expected.end());
    ASSERT_EQ(map.table.size(), expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_EQ(map.table[k].id, expected[k]);
    const auto entry = [&](Id id) {
        return *std::find_if(map.table.begin(), map.table.end(), [&](const auto& l) { return l.id == id; });
    };
    EXPECT_EQ(entry(kC).pixels, 4u);
    EXPECT_DOUBLE_EQ(entry(kC).coverage, 4.0);
    if (kB < kA) {
        EXPECT_EQ(entry(kB).pixels, 16u);
        EXPECT_NEAR(entry(kB).coverage, 8 * 0.6 + 8 * 0.5, 1e-5);
    } else {
        EXPECT_EQ(entry(kB).pixels, 8u);
        EXPECT_NEAR(entry(kB).coverage, 8 * 0.6, 1e-5);
        EXPECT_EQ(entry(kA).pixels, 8u);
    }
}

TEST(Labels, ASelectionKeepsOnlyItsIdsAndTheOthersStillCompete) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(write_ranked_sample(dir));
    const CryptomatteType& type = file.type("CryptoObject");
    const IdSet only_a{kA};
    const LabelMap map = compute_labels(file, type, &only_a);
    // Row 0 is b's, so a (beneath it) does not get it.
    for (int x = 0; x < 8; ++x) EXPECT_EQ(map.at(x, 0), 0u) << x;
    const std::uint32_t row1 = map.at(0, 1);
    if (kA < kB) {
        ASSERT_EQ(map.table.size(), 1u);
        EXPECT_EQ(map.table[0].id, kA);
        EXPECT_EQ(row1, 1u);
    } else {
        EXPECT_TRUE(map.table.empty());
        EXPECT_EQ(row1, 0u);
    }
    const IdSet none;
    EXPECT_TRUE(compute_labels(file, type, &none).table.empty());
}

TEST(Labels, ARegionOutsideTheDataWindowIsUnlabelledAndRanksInMemoryAgree) {
    TempDir dir;
    const CryptomatteFile file = CryptomatteFile::open(write_ranked_sample(dir));
    const CryptomatteType& type = file.type("CryptoObject");
    const Box region{2, 3, 9, 4};  // runs two columns past the data window
    const LabelMap from_file = compute_labels(file, type, nullptr, region, 2);
    ASSERT_EQ(from_file.window, region);
    EXPECT_EQ(label_id(from_file, 3, 4), kC);
    EXPECT_EQ(from_file.at(9, 4), 0u);
    const LabelMap from_ranks = compute_labels(read_ranks(file, type), nullptr, region, 1);
    EXPECT_EQ(from_ranks.labels, from_file.labels);
    ASSERT_EQ(from_ranks.table.size(), from_file.table.size());
    EXPECT_EQ(from_ranks.table[0].pixels, 2u);
}
