// Internal: compressing one assembled scanline chunk, the steps core's two EXR writers share
// (chunk_writer.h for mattes, scanline_writer.h for whole files): ZIP's byte split and
// predictor deflated by libdeflate, and OpenEXRCore's own compressors (RLE, PIZ, and ZIP past
// the seam of zip_seam.h) run on a context that is writing the part.
#pragma once

#include <openexr.h>

#include <cstddef>
#include <vector>

struct libdeflate_compressor;

namespace cryptomatte::detail {

// OpenEXR's ZIP preparation: the even bytes, then the odd ones, then each byte replaced by
// its difference from the one before, plus 128 (the decoder's undo_predictor and interleave
// reverse it).
void split_and_predict(const unsigned char* raw, std::size_t n, unsigned char* out) noexcept;

// A ZIP chunk's deflater: libdeflate at level 4, within a few percent of zlib's default size on
// mattes and several times faster. One per thread.
class ZipDeflater {
public:
    ZipDeflater();
    ~ZipDeflater();
    ZipDeflater(const ZipDeflater&) = delete;
    ZipDeflater& operator=(const ZipDeflater&) = delete;

    // `raw` (`size` bytes, EXR's chunk layout) as a ZIP chunk into `out`: split, predicted and
    // deflated. `out` holds `size` raw bytes instead when that would not shrink them, as OpenEXR
    // stores such chunks.
    void compress(const unsigned char* raw, std::size_t size, std::vector<unsigned char>& out);
    // The deflate step alone, of bytes already split and predicted.
    std::size_t deflate(const unsigned char* prepared, std::size_t size, std::vector<unsigned char>& out);

private:
    libdeflate_compressor* compressor_;
    std::vector<unsigned char> prepared_;
};

// OpenEXRCore's compressor for the chunk of `part` at line `y` of `context`, which must be
// writing (its header written): `raw` (`size` bytes) into `out`, stored as it is when that
// would not shrink it. Throws std::runtime_error when Core fails (the caller names the file).
void compress_with_openexr(exr_context_t context, int part, int y, unsigned char* raw, std::size_t size,
                           std::vector<unsigned char>& out);

}  // namespace cryptomatte::detail
