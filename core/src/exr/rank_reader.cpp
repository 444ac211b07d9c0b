#include "exr/rank_reader.h"

#include "accelerator_log.h"
#include "exr/compression.h"
#include "huge_pages.h"

#include <fmt/format.h>

#include <algorithm>

namespace cryptomatte::detail {

RankReader::RankReader(const CryptomatteFile& file, const CryptomatteType& type, int threads)
    : file_(file), type_(type), window_(type.data_window), ranks_(type.rank_count()) {
    // 64 rows keep the chunks of most compressions whole; DWAB's hold 256.
    block_rows_ = std::max(block_rows_, lines_per_chunk(type.compression));
    std::vector<ChannelRef> channels;
    for (const Rank& rank : type.layout.ranks) {
        channels.push_back(rank.id);
        channels.push_back(rank.coverage);
    }
    ChunkDecoder::Opened opened = ChunkDecoder::open(file, channels, window_, threads);
    report_accelerator(kChunkDecoder, file.path().string(), opened.decline, std::move(opened.detail));
    fast_ = std::move(opened.decoder);
    if (!fast_) exr_ = open_exr(file);
}

RankReader::~RankReader() = default;

void RankReader::read(int y0, int y1) {
    y0_ = y0;
    rows_ = static_cast<std::size_t>(y1 - y0 + 1);
    const std::size_t plane_floats = rows_ * static_cast<std::size_t>(width());
    if (buffer_.capacity() < 2 * ranks_ * plane_floats) reserve_in_huge_pages(buffer_, 2 * ranks_ * plane_floats);
    // Cleared only when the parts leave pixels unwritten: clearing a 4K block for nothing cost
    // as much as a tenth of decoding it.
    if (fast_ && fast_->covers_window()) buffer_.resize(2 * ranks_ * plane_floats);
    else buffer_.assign(2 * ranks_ * plane_floats, 0.0f);
    std::vector<float*> planes;
    for (std::size_t p = 0; p < 2 * ranks_; ++p) planes.push_back(buffer_.data() + p * plane_floats);
    // Should the fast path fail part-way, OpenEXR rewrites every pixel it wrote: the same parts.
    decode(y0, y1, planes);
}

void RankReader::read_into(int y0, int y1, RankImage& image) {
    std::vector<float*> planes;
    for (std::size_t r = 0; r < ranks_; ++r) {
        planes.push_back(image.ids(r) + image.index(window_.xmin, y0));
        planes.push_back(image.coverages(r) + image.index(window_.xmin, y0));
    }
    decode(y0, y1, planes);
}

void RankReader::decode(int y0, int y1, const std::vector<float*>& planes) {
    if (fast_ && fast_->read(y0, y1, planes)) return;
    if (fast_)
        report_accelerator(kChunkDecoder, file_.path().string(), "damaged-chunk",
                           fmt::format("a chunk of rows {} to {} did not decode; OpenEXR's reader rereads them", y0, y1));
    // Not the fast path's layout, or a damaged chunk: OpenEXR reads it, or says what is wrong.
    std::vector<ChannelRef> channels;
    for (std::size_t r = 0; r < ranks_; ++r) {
        channels.push_back(type_.layout.ranks[r].id);
        channels.push_back(type_.layout.ranks[r].coverage);
    }
    if (!exr_) exr_ = open_exr(file_);
    // A block at a time, as the chunks lie: OpenEXR buffers what one call reads, and a whole
    // frame of a tiled file in one call cost seconds (found by fuzz_exr).
    for_each_block_rows(y0, y1, [&](int b0, int b1) {
        std::vector<float*> rows;
        for (float* plane : planes) rows.push_back(plane + static_cast<std::size_t>(b0 - y0) * width());
        read_channel_rows(*exr_, channels, window_, b0, b1, rows, file_.path().string(), type_.name());
    });
}

}  // namespace cryptomatte::detail
