// Internal: the chunks a file's offset tables lack, found with OpenEXRCore from the tables and
// the chunk headers alone (nothing is decompressed), so info and lint see a render that died.
#pragma once

#include <cryptomatte/file.h>

#include <filesystem>
#include <vector>

namespace cryptomatte::detail {

// The parts with missing chunks: an offset of 0 or past the end of the file, or a chunk
// header that cannot be read there. Empty when the file cannot be opened this way.
std::vector<IncompletePart> incomplete_parts(const std::filesystem::path& path);

}  // namespace cryptomatte::detail
