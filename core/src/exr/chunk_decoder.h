// Internal: a faster decoder for the layouts renderers write, scanline parts in ZIP, ZIPS, PIZ,
// RLE or no compression with float and half channels (halves converted to float exactly, as
// OpenEXR's reader converts them). OpenEXRCore reads the raw chunks; libdeflate
// inflates ZIP and ZIPS (several times faster than zlib, which OpenEXR 3.1 uses) and only the
// wanted channels are de-interleaved; PIZ and RLE go through OpenEXRCore's own decode
// pipeline, unpacking only the wanted channels. Chunks decode in parallel, each worker keeping
// its inflater and buffers from one read to the next.
//
// It is an accelerator, not a second reader: when a file is anything else (open() says why), or
// a chunk is damaged in any way ("damaged-chunk"), it reports failure and the caller reads
// through OpenEXR, which gives
// the same pixels and OpenEXR's own error. tests/test_chunk_decoder.cpp checks that both
// paths give bit-identical results. CRYPTOMATTE_DECODER=openexr in the environment turns it
// off (to measure against OpenEXR, or to rule it out).
#pragma once

#include <cryptomatte/file.h>

#include <memory>
#include <string>
#include <vector>

namespace cryptomatte::detail {

class ChunkDecoder {
public:
    // A decoder, or none and why (a code of docs/performance.md's list, and words).
    struct Opened {
        std::unique_ptr<ChunkDecoder> decoder;
        std::string decline;
        std::string detail;
    };
    // No decoder when the fast path does not apply to these channels of `file`: turned off,
    // "not-float", "not-scanline", "compression", "subsampled", "part-wider", "unreadable" or
    // "no-pixels". `window` is the area the planes cover; `threads` decode chunks in parallel.
    static Opened open(const CryptomatteFile& file, const std::vector<ChannelRef>& channels, const Box& window,
                       int threads);
    ~ChunkDecoder();

    // As read_channel_rows: rows [y0, y1] of every channel into its plane, row y0 first, leaving
    // pixels a part does not hold as they are. False when anything went wrong: the caller then
    // reads the rows through OpenEXR, which overwrites whatever was written here.
    bool read(int y0, int y1, const std::vector<float*>& planes) noexcept;
    // Whether every pixel of the window is in the parts read, so read() writes all of each
    // plane's rows and the caller need not clear them first.
    bool covers_window() const noexcept;

    struct Impl;

private:
    explicit ChunkDecoder(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

// False when CRYPTOMATTE_DECODER=openexr is set.
bool chunk_decoder_enabled() noexcept;

}  // namespace cryptomatte::detail
