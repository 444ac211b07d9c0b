// COCO run-length encoding (cryptomatte/coco_rle.h): the compressed strings against strings
// the COCO API wrote and against the format's rules worked by hand, malformed strings, and
// the masks of label images against a decoder written here, independently of the encoder.
#include "support/coco_mask.h"
#include "support/fixtures.h"

#include <cryptomatte/coco_rle.h>
#include <cryptomatte/file.h>
#include <cryptomatte/labels.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <numeric>
#include <random>

using namespace cryptomatte;
using namespace cryptomatte::test;

namespace {

// What the encoder must match: every label's mask, decoded, equals where the labels are k,
// its area and its box as counted from the pixels.
void expect_masks_decode_to_labels(const std::vector<std::uint32_t>& labels, int width, int height,
                                   std::uint32_t label_count) {
    const std::vector<CocoRle> masks = coco_rle_of_labels(labels.data(), width, height, label_count);
    ASSERT_EQ(masks.size(), label_count);
    for (std::uint32_t k = 0; k < label_count; ++k) {
        SCOPED_TRACE(fmt::format("label {} of {}x{}", k, width, height));
        const CocoRle& m = masks[k];
        EXPECT_EQ(m.width, width);
        EXPECT_EQ(m.height, height);
        const std::vector<std::uint8_t> mask = decode_coco_mask(m.counts, width, height);
        std::uint64_t area = 0;
        int x0 = width, y0 = height, x1 = -1, y1 = -1;
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                const bool in = labels[std::size_t(y) * width + x] == k;
                ASSERT_EQ(mask[std::size_t(y) * width + x], in ? 1 : 0) << x << "," << y;
                if (!in) continue;
                ++area;
                x0 = std::min(x0, x);
                y0 = std::min(y0, y);
                x1 = std::max(x1, x);
                y1 = std::max(y1, y);
            }
        EXPECT_EQ(m.area(), area);
        const std::array<std::uint32_t, 4> box =
            area ? std::array<std::uint32_t, 4>{std::uint32_t(x0), std::uint32_t(y0), std::uint32_t(x1 - x0 + 1),
                                                std::uint32_t(y1 - y0 + 1)}
                 : std::array<std::uint32_t, 4>{0, 0, 0, 0};
        EXPECT_EQ(m.bbox(), box);
        // Runs after the first are never empty, as the COCO API writes them.
        for (std::size_t i = 1; i < m.counts.size(); ++i) EXPECT_GT(m.counts[i], 0u) << i;
        // And the compressed string says the same counts.
        EXPECT_EQ(parse_coco_rle_string(coco_rle_string(m.counts)), m.counts);
    }
}

}  // namespace

TEST(CocoRleString, MatchesStringsTheCocoApiWrote) {
    // A 50 x 70 mask that pycocotools encoded (published with a decoder, armengot/COCOtoolsFORK):
    // its counts sum to the image, and writing them again gives the same bytes.
    const std::string written =
        "0g05b08J4M2N2NA^O1`0OCO=0E090H080IO68DH;>@C>a0_O_O`0j0OWOF<:CM72I24NL43JM92FN;1ENKO72L0LO91J0MO92INO0NO"
        "122OO0M031O000NO31OO11MO40N011MO41MO21L06OL021L06OL021L06OL021L060J040L060J040L060J040L060J040L060J040L06"
        "0J040L060KO31L060KO31L06OL021L06OL021L06OL021MO41MO21MO40N100NO310O00M0310O00NO1220NO92IONO91KOMO72M0<1E"
        "O:2GN63KM34OLM73JF<;=1G_O_Ob0=AC`07EH=1IO71H090F0:1DO>1_O1b0>2N2N3L6H]O";
    const std::vector<std::uint32_t> counts = parse_coco_rle_string(written);
    EXPECT_EQ(std::accumulate(counts.begin(), counts.end(), std::uint64_t(0)), 50u * 70u);
    EXPECT_EQ(counts.front(), 0u);  // the mask starts with a 1: an empty first run of 0s
    EXPECT_EQ(coco_rle_string(counts), written);
    const CocoRle rle{50, 70, counts};
    EXPECT_GT(rle.area(), 0u);
    EXPECT_LT(rle.area(), 50u * 70u);
}

TEST(CocoRleString, FollowsTheFormatsRulesWorkedByHand) {
    EXPECT_EQ(coco_rle_string({3}), "3");       // 3 + 48
    EXPECT_EQ(coco_rle_string({32}), "P1");     // groups 0 (continued: 0 + 32 + 48) and 1
    EXPECT_EQ(coco_rle_string({100}), "T3");    // 100 = 4 + 3·32
    EXPECT_EQ(coco_rle_string({0, 4}), "04");   // a 2 x 2 mask of 1s
    EXPECT_EQ(coco_rle_string({1, 2, 1}), "121");
    // The fourth count is written as its difference from the second: 4 - 3 = 1.
    EXPECT_EQ(coco_rle_string({5, 3, 2, 4}), "5321");
    // A negative difference, 2 - 10 = -8: group 24 has its sign bit, so it ends the count.
    EXPECT_EQ(coco_rle_string({0, 10, 5, 2}), "0:5H");
    // 16 needs a second group: its own 0x10 bit would read as a sign (16 + 32 + 48 is '`').
    EXPECT_EQ(coco_rle_string({16}), "`0");
    EXPECT_EQ(coco_rle_string({}), "");
    for (const std::vector<std::uint32_t>& counts :
         {std::vector<std::uint32_t>{0}, {7}, {0, 4, 0}, {2, 3, 1}, {1, 2, 2, 2, 5}, {10, 1, 10, 1, 10, 1, 10},
          {3, 7, 2, 9, 4, 1, 8, 6, 5, 2, 11, 3}, {100000, 5, 99999, 7}, {50, 40, 30, 20, 10, 5, 1},
          {0, 4000000000u, 1, 4000000000u}})
        EXPECT_EQ(parse_coco_rle_string(coco_rle_string(counts)), counts);
    std::mt19937 random(20261224);
    for (int round = 0; round < 200; ++round) {
        std::vector<std::uint32_t> counts(random() % 40 + 1);
        for (std::uint32_t& c : counts) c = random() % 5000;
        EXPECT_EQ(parse_coco_rle_string(coco_rle_string(counts)), counts);
    }
}

TEST(CocoRleString, MalformedStringsAreErrorsThatSayWhere) {
    const Location where{"shot/instances.json", ""};
    const auto message = [&](std::string_view text) {
        try {
            parse_coco_rle_string(text, where);
        } catch (const Error& e) {
            EXPECT_EQ(e.code(), "bad-rle");
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(message("04~"), "shot/instances.json: COCO RLE counts: '~' is not a COCO RLE character at character 3 of 3");
    EXPECT_EQ(message("0 4"), "shot/instances.json: COCO RLE counts: ' ' is not a COCO RLE character at character 2 of 3");
    EXPECT_EQ(message("0P"), "shot/instances.json: COCO RLE counts: a count cut off at character 2 of 2");
    EXPECT_EQ(message("H"), "shot/instances.json: COCO RLE counts: a count of -8 at character 1 of 1");
    EXPECT_EQ(message("PPPPPPPPPP1"), "shot/instances.json: COCO RLE counts: a count longer than any image at character 1 of 11");
}

TEST(CocoRleOfLabels, EveryLabelsMaskDecodesToItsPixels) {
    // Runs over a column's end, a label in the first and the last pixel, one never used.
    const std::vector<std::uint32_t> labels = {
        1, 0, 2, 2,  //
        1, 0, 0, 2,  //
        1, 1, 0, 2,
    };
    expect_masks_decode_to_labels(labels, 4, 3, 4);
    const std::vector<CocoRle> masks = coco_rle_of_labels(labels.data(), 4, 3, 4);
    // Column-major: label 1 is x = 0 (3 pixels) and (1, 2); label 2 is (2, 0) and x = 3.
    EXPECT_EQ(masks[1].counts, (std::vector<std::uint32_t>{0, 3, 2, 1, 6}));
    EXPECT_EQ(masks[2].counts, (std::vector<std::uint32_t>{6, 1, 2, 3}));
    EXPECT_EQ(masks[3].counts, (std::vector<std::uint32_t>{12}));
    EXPECT_EQ(masks[2].bbox(), (std::array<std::uint32_t, 4>{2, 0, 2, 3}));
    std::mt19937 random(7);
    for (int round = 0; round < 50; ++round) {
        const int w = int(random() % 23) + 1, h = int(random() % 17) + 1;
        const std::uint32_t n = random() % 6 + 1;
        std::vector<std::uint32_t> image(std::size_t(w) * h);
        // Blocks, so that runs are long and cross columns.
        for (std::size_t i = 0; i < image.size(); ++i) image[i] = random() % 4 == 0 ? random() % n : (i ? image[i - 1] : 0);
        expect_masks_decode_to_labels(image, w, h, n);
    }
    expect_masks_decode_to_labels({}, 0, 0, 2);
}

TEST(CocoRleOfLabels, TheSamplesLabelMapsDecodePixelForPixel) {
    for (const std::string& path : {kCornell, kSpecial, kMulti}) {
        const CryptomatteFile file = CryptomatteFile::open(path);
        for (const CryptomatteType& type : file.types()) {
            SCOPED_TRACE(path + " " + type.name());
            const LabelMap map = compute_labels(file, type);
            expect_masks_decode_to_labels(map.labels, map.window.width(), map.window.height(),
                                          std::uint32_t(map.table.size() + 1));
        }
    }
}
