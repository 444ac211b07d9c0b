// Internal: streaming reads of one type's rank channels, a block of rows at a time,
// into planar float buffers. Matte and pick share it, so both read only what they need.
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/rank_image.h>

#include "exr/chunk_decoder.h"
#include "exr/exr_access.h"

#include <ImfMultiPartInputFile.h>

#include <algorithm>
#include <memory>
#include <vector>

namespace cryptomatte::detail {

class RankReader {
public:
    // `threads` decode chunks in parallel (the fast path; OpenEXR's reader uses its own pool).
    // 0 is every core, as everywhere in the API.
    RankReader(const CryptomatteFile& file, const CryptomatteType& type, int threads);
    ~RankReader();

    // Rows [y0, y1] in display coordinates, which must lie in the type's data window.
    // Columns cover the data window; pixels a part does not hold read as ID 0, coverage 0.
    void read(int y0, int y1);
    // Rows [y0, y1] straight into `image`, with no copy: its window must hold those rows and
    // have the data window's columns (spans_columns).
    void read_into(int y0, int y1, RankImage& image);
    bool spans_columns(const Box& box) const noexcept {
        return box.xmin == window_.xmin && box.xmax == window_.xmax;
    }

    int xmin() const noexcept { return window_.xmin; }
    int width() const noexcept { return window_.width(); }
    int y0() const noexcept { return y0_; }
    std::size_t rank_count() const noexcept { return ranks_; }
    // Row y (display) of rank r; valid after read() covered y.
    const float* ids(std::size_t r, int y) const noexcept { return row(2 * r, y); }
    const float* coverages(std::size_t r, int y) const noexcept { return row(2 * r + 1, y); }

    // Calls visit(y0, y1) for rows [ymin, ymax] in blocks aligned to the data window, so EXR
    // chunks are never split.
    template <typename Visit>
    void for_each_block_rows(int ymin, int ymax, Visit&& visit) const {
        for (int y0 = ymin; y0 <= ymax;) {
            const int block_end = window_.ymin + ((y0 - window_.ymin) / block_rows_ + 1) * block_rows_ - 1;
            const int y1 = std::min(ymax, block_end);
            visit(y0, y1);
            y0 = y1 + 1;
        }
    }
    // The same, each block read() before visit(y0, y1).
    template <typename Visit>
    void for_each_block(int ymin, int ymax, Visit&& visit) {
        for_each_block_rows(ymin, ymax, [&](int y0, int y1) {
            read(y0, y1);
            visit(y0, y1);
        });
    }

private:
    void decode(int y0, int y1, const std::vector<float*>& planes);
    const float* row(std::size_t channel, int y) const noexcept {
        return buffer_.data() + (channel * rows_ + static_cast<std::size_t>(y - y0_)) * width();
    }

    const CryptomatteFile& file_;
    const CryptomatteType& type_;
    std::unique_ptr<ChunkDecoder> fast_;  // null when the file is not in its layout
    ExrInput exr_;                        // opened on first need
    Box window_;
    std::size_t ranks_ = 0;
    int block_rows_ = 64;
    int y0_ = 0;
    std::size_t rows_ = 0;
    std::vector<float> buffer_;
};

}  // namespace cryptomatte::detail
