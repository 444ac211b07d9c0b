// Internal: the mirror of the chunk decoder, for the EXRs we write most (mattes: one or more
// scanline parts of float or half channels, in any lossless compression). Chunks are packed in
// parallel and written by OpenEXRCore: ZIP, ZIPS and sparse RLE chunks as below, dense RLE and
// PIZ by OpenEXRCore's own compressors, a batch of chunks at a time. A chunk that would not shrink is stored as it is,
// as OpenEXR does.
// tests/test_chunk_writer.cpp checks that OpenEXR's reader decodes the files to exactly what
// OpenEXR's own writer's files hold.
//
// Each channel is given as the box where it may be non-zero, so an image of a thousand mattes,
// each a small box in a frame of zeros, costs what its boxes hold:
//   - a chunk that is mostly data is assembled whole, given ZIP's predictor and deflated by
//     libdeflate;
//   - a sparse one never is. Only its boxes' non-zero stretches are assembled, each coded as a
//     deflate block of its own (fixed Huffman codes with short-distance repeats, stored when that
//     would not shrink it, zlib for long ones), and every stretch of zeros between them (after
//     ZIP's predictor, bytes of 128) is a deflate block made once per length and spliced in, its
//     checksum combined arithmetically: the technique of pigz and zlib's gzjoin.
//
// It is an accelerator: it declines only for the reasons chunk_writer_declines() gives, saying
// which, and the caller writes through OpenEXR and reports the decline (accelerators.h).
// CRYPTOMATTE_WRITER=openexr in the environment turns it off.
#pragma once

#include <cryptomatte/image.h>

#include <ImfCompression.h>
#include <ImfPixelType.h>

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace cryptomatte::detail {

// One channel of an image to write: its pixels over `box`, rows `stride` floats apart; the
// channel is 0 everywhere else in the image's window. An empty box: 0 everywhere.
struct ChannelPixels {
    std::string name;
    Box box;
    const float* pixels = nullptr;
    std::size_t stride = 0;
};

// What the chunk writer did: wrote the file (no decline), or declined with a code of
// docs/performance.md's list ("When a fast path declines"), having written nothing.
struct ChunkWriteOutcome {
    std::string decline;
    std::string detail;
    bool written() const noexcept { return decline.empty(); }
};

// Why the chunk writer would decline these outputs, or nothing (written() true): turned off,
// a pixel type other than float and half, a lossy compression, no pixels, or chunks over 2 GiB.
ChunkWriteOutcome chunk_writer_declines(const Box& window, std::size_t channels, Imf::Compression compression,
                                        Imf::PixelType type);

// Writes one part over `window` to `path`, or declines (chunk_writer_declines) having written
// nothing. Channels are stored as `type` (FLOAT or HALF, rounded as OpenEXR rounds); names over
// 31 bytes set EXR's long-name flag. `threads` pack chunks in parallel, a batch of about
// `batch_bytes` of raw chunks at a time (0: 256 MB, 4 GB in ZIP). Once it has begun, a failure
// is an Error naming `path` and the step (the file removed), never a silent hand-over.
ChunkWriteOutcome write_exr_chunks(const std::filesystem::path& path, const Box& window, const Box& display_window,
                                   const std::vector<ChannelPixels>& channels,
                                   const std::map<std::string, std::string>& metadata, Imf::Compression compression,
                                   Imf::PixelType type, int threads, std::size_t batch_bytes = 0);

// One part of a multi-part output: its name, data window, channels and string attributes.
struct PartPixels {
    std::string name;  // empty: a single part without a name
    Box window;
    std::vector<ChannelPixels> channels;
    const std::map<std::string, std::string>* metadata = nullptr;
};

// Every part into one file, in order, each over its own window, with the display window shared:
// the parts layout of many cropped mattes. Declines and fails as write_exr_chunks.
ChunkWriteOutcome write_exr_part_chunks(const std::filesystem::path& path, const Box& display_window,
                                        const std::vector<PartPixels>& parts, Imf::Compression compression,
                                        Imf::PixelType type, int threads, std::size_t batch_bytes = 0);

// The same for every channel of `image`, over its window.
ChunkWriteOutcome write_exr_chunks(const std::filesystem::path& path, const FloatImage& image,
                                   Imf::Compression compression, Imf::PixelType type, int threads);

// False when CRYPTOMATTE_WRITER=openexr is set.
bool chunk_writer_enabled() noexcept;

}  // namespace cryptomatte::detail
