// Internal: the chunks a file's offset tables lack, found with OpenEXRCore from the tables and
// the chunk headers alone (nothing is decompressed), so info and lint see a render that died.
#pragma once

#include "exr/core_context.h"

#include <cryptomatte/file.h>

#include <vector>

namespace cryptomatte::detail {

// The parts with missing chunks: an offset of 0 or past the end of the file, or a chunk
// header that cannot be read there.
std::vector<IncompletePart> incomplete_parts(const CoreReadContext& file);

}  // namespace cryptomatte::detail
