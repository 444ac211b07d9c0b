// Internal: OpenEXR compressions by the names the tools use ("zip", "piz", ...), in one table
// for what files report, what writers accept, which ones would corrupt IDs, their scanlines
// per chunk and their OpenEXRCore codes: every fact about a compression is here.
#pragma once

#include <ImfCompression.h>
#include <openexr.h>

#include <string>

namespace cryptomatte::detail {

// "zip", "dwab", ...; "unknown" for anything else.
const char* compression_name(Imf::Compression compression) noexcept;
// Lossy compressions round floats, so IDs stored with them no longer match their names.
bool is_lossy(Imf::Compression compression) noexcept;
bool is_lossy(const std::string& name) noexcept;
// The same compression as OpenEXRCore names it (EXR_COMPRESSION_NONE for an unknown one).
exr_compression_t core_compression(Imf::Compression compression) noexcept;
// Scanlines per chunk of a scanline part; 0 for an unknown compression.
int lines_per_chunk(Imf::Compression compression) noexcept;
// The same for the byte a header holds, which may be any value: never cast to the enum first.
int lines_per_chunk_of_code(int code) noexcept;
int lines_per_chunk(const std::string& name) noexcept;
// The lossless compression called `name`; an Error naming `file` for a lossy or unknown one.
Imf::Compression lossless_compression(const std::string& name, const std::string& file);

}  // namespace cryptomatte::detail
