// Test support: COCO's run-length masks decoded here, apart from core's encoder, so that
// every test compares the encoder's runs with pixels it did not produce.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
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

}  // namespace cryptomatte::test
