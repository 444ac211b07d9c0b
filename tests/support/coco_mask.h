// Test support: COCO's run-length masks decoded here, apart from core's encoder, so that
// every test compares the encoder's runs with pixels it did not produce.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace cryptomatte::test {

// The mask `counts` describe, row-major: runs alternate 0 and 1, from 0, down each column in turn.
inline std::vector<std::uint8_t> decode_coco_mask(const std::vector<std::uint32_t>& counts, int width, int height) {
    std::vector<std::uint8_t> mask(std::size_t(width) * std::size_t(height), 0);
    std::size_t at = 0;
    for (std::size_t i = 0; i < counts.size(); ++i)
        for (std::uint32_t n = 0; n < counts[i] && at < mask.size(); ++n, ++at)
            if (i % 2 == 1) mask[(at % std::size_t(height)) * std::size_t(width) + at / std::size_t(height)] = 1;
    std::uint64_t total = 0;
    for (std::uint32_t c : counts) total += c;
    EXPECT_EQ(total, mask.size()) << "the counts do not sum to the image";
    return mask;
}

// The counts of a compressed string, read as COCO's format describes it: 6 bits per character
// after subtracting 48, 5 of them data (least significant group first), 0x20 "more follows",
// 0x10 of the last the sign; from the fourth count on, each is a difference from the count two
// before. Empty on a malformed string (with a test failure).
inline std::vector<std::uint32_t> decode_coco_string(const std::string& text) {
    std::vector<long long> counts;
    std::size_t p = 0;
    while (p < text.size()) {
        long long value = 0;
        int groups = 0;
        int c = 0;
        do {
            if (p >= text.size()) {
                ADD_FAILURE() << "cut off: " << text;
                return {};
            }
            c = text[p++] - 48;
            value += static_cast<long long>(c & 0x1f) << (5 * groups++);
        } while (c & 0x20);
        if (c & 0x10) value -= 1LL << (5 * groups);  // negative: the last group's top bit
        if (counts.size() > 2) value += counts[counts.size() - 2];
        counts.push_back(value);
    }
    std::vector<std::uint32_t> out;
    for (long long v : counts) {
        EXPECT_GE(v, 0) << text;
        out.push_back(static_cast<std::uint32_t>(v));
    }
    return out;
}

}  // namespace cryptomatte::test
