// Internal: the mirror of the chunk decoder, for the EXRs we write most (mattes: float
// channels, one scanline part, ZIP or ZIPS). Each chunk's lines are assembled, the ZIP
// predictor applied and the bytes deflated with libdeflate, chunks in parallel; OpenEXRCore
// writes the header and the packed chunks. A chunk that would not shrink is stored as it is,
// as OpenEXR does. tests/test_chunk_writer.cpp checks that OpenEXR's reader decodes the files
// to exactly what OpenEXR's own writer's files hold.
//
// It is an accelerator: for anything else (half outputs, other compressions) or when
// anything goes wrong it writes nothing and says so, and the caller writes through OpenEXR.
// CRYPTOMATTE_WRITER=openexr in the environment turns it off.
#pragma once

#include <cryptomatte/image.h>

#include <ImfCompression.h>

#include <filesystem>

namespace cryptomatte::detail {

// Writes `image` to `path` and returns true, or returns false having left nothing at `path`
// when the fast path does not apply or failed. `threads` compress chunks in parallel.
bool write_exr_chunks(const std::filesystem::path& path, const FloatImage& image, Imf::Compression compression,
                      int threads) noexcept;

// False when CRYPTOMATTE_WRITER=openexr is set.
bool chunk_writer_enabled() noexcept;

}  // namespace cryptomatte::detail
