// Reading and writing Cryptomatte header metadata (the TypeMetadata of file.h).
#pragma once

#include <cryptomatte/file.h>

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace cryptomatte {

inline constexpr const char* kSupportedHash = "MurmurHash3_32";
inline constexpr const char* kSupportedConversion = "uint32_to_float32";

// A type's metadata as found, its embedded manifest left as a view into the header (50 MB for
// a million names: copied only when it is not parsed).
struct ScannedType {
    TypeMetadata metadata;  // `manifest` left empty
    std::optional<std::string_view> manifest;
};

// All types described by these string attributes (name, value), in key order. Keys
// without a name are reported as warnings and skipped. When the same key appears with
// and without "exr/", the unprefixed one wins, with a warning.
std::vector<ScannedType> scan_metadata(
    const std::vector<std::pair<std::string, std::string_view>>& string_attributes,
    const std::string& file, Warnings* warnings = nullptr);

// The key a writer should use for a type name: the first 7 hex digits of its ID.
std::string metadata_key_for(std::string_view type_name);

}  // namespace cryptomatte
