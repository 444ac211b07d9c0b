// COCO's run-length encoding of binary masks, as COCO's instances.json holds them in a
// segmentation's "counts": for an h × w mask read in column-major order (down each column,
// then the next column), the lengths of alternating runs of 0s and 1s, the first of 0s (it
// may be empty); and its compressed string form, the COCO API's rleToString.
#pragma once

#include <cryptomatte/error.h>

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

struct CocoRle {
    int height = 0;
    int width = 0;
    std::vector<std::uint32_t> counts;  // sums to height × width

    // The mask's 1s.
    std::uint64_t area() const noexcept;
    // [x, y, width, height] of the 1s, as the COCO API's toBbox gives it; all 0 for no 1s.
    std::array<std::uint32_t, 4> bbox() const noexcept;
};

// The mask of every label of a label image at once: `labels` is row-major, width × height,
// each below `label_count`; result[k] is the mask of label k (result[0] that of the pixels
// labelled 0). One pass, in column-major order.
std::vector<CocoRle> coco_rle_of_labels(const std::uint32_t* labels, int width, int height,
                                        std::uint32_t label_count);

// The compressed string of `counts`, byte for byte as the COCO API writes it: each count (from
// the fourth on, its difference from the count two before it) in little-endian groups of 5
// bits, sign-extended, each written as 48 + the group, plus 32 when another group follows.
std::string coco_rle_string(const std::vector<std::uint32_t>& counts);

// The counts a compressed string holds. A malformed string (a character outside '0' to 'o',
// a count cut off, a count below 0 or above 2³² − 1) is an Error naming `where` and the
// character's position.
std::vector<std::uint32_t> parse_coco_rle_string(std::string_view text, const Location& where = {});

}  // namespace cryptomatte
