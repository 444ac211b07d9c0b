// Outputs made from an input: never over the files it was read from, and named per matte.
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>

#include <filesystem>
#include <string>

namespace cryptomatte {

// `write` with the EXR of `type` and its sidecar manifest added to the inputs it must not overwrite.
WriteOptions protecting_inputs(const CryptomatteFile& file, const CryptomatteType& type, WriteOptions write);

// `pattern` with every {name} (kDecryptNameToken) replaced by `stem` (a NamedStem's).
std::filesystem::path output_for_stem(const std::filesystem::path& pattern, const std::string& stem);

}  // namespace cryptomatte
