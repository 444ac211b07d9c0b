// Cryptomatte header metadata: cryptomatte/<key>/{name,hash,conversion,manifest,
// manif_file}, also under Nuke's "exr/" prefix.
#pragma once

#include <cryptomatte/error.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cryptomatte {

inline constexpr const char* kSupportedHash = "MurmurHash3_32";
inline constexpr const char* kSupportedConversion = "uint32_to_float32";

struct TypeMetadata {
    std::string key;     // as found in the header, never derived
    std::string prefix;  // "cryptomatte/" or "exr/cryptomatte/"
    std::string name;
    std::string hash;
    std::string conversion;
    std::optional<std::string> manifest;    // embedded JSON
    std::optional<std::string> manif_file;  // sidecar path, relative to the EXR

    // Empty when supported, else why not ("unsupported hash 'md5' ...").
    std::string unsupported_reason() const;
};

// All types described by these string attributes (name, value), in key order. Keys
// without a name are reported as warnings and skipped. When the same key appears with
// and without "exr/", the unprefixed one wins, with a warning.
std::vector<TypeMetadata> scan_metadata(
    const std::vector<std::pair<std::string, std::string>>& string_attributes,
    const std::string& file, Warnings* warnings = nullptr);

// The key a writer should use for a type name: the first 7 hex digits of its ID.
std::string metadata_key_for(std::string_view type_name);

}  // namespace cryptomatte
