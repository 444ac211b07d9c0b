#include <cryptomatte/id.h>
#include "metadata.h"

#include <fmt/format.h>

#include <map>

namespace cryptomatte {

namespace {

constexpr std::string_view kPrefixes[] = {"cryptomatte/", "exr/cryptomatte/"};

}  // namespace

std::string TypeMetadata::unsupported_reason() const {
    if (hash != kSupportedHash)
        return hash.empty() ? fmt::format("no hash given (expected '{}')", kSupportedHash)
                            : fmt::format("unsupported hash '{}' (only '{}' is defined)", hash,
                                          kSupportedHash);
    if (conversion != kSupportedConversion)
        return conversion.empty()
                   ? fmt::format("no conversion given (expected '{}')", kSupportedConversion)
                   : fmt::format("unsupported conversion '{}' (only '{}' is defined)", conversion,
                                 kSupportedConversion);
    return {};
}

std::vector<ScannedType> scan_metadata(
    const std::vector<std::pair<std::string, std::string_view>>& string_attributes,
    const std::string& file, Warnings* warnings) {
    // key -> (prefix index -> metadata); the unprefixed spelling wins when both exist.
    std::map<std::string, std::map<std::size_t, ScannedType>> found;
    for (const auto& [attribute, value] : string_attributes) {
        for (std::size_t p = 0; p < std::size(kPrefixes); ++p) {
            const std::string_view prefix = kPrefixes[p];
            if (!std::string_view(attribute).starts_with(prefix)) continue;
            const std::string_view rest = std::string_view(attribute).substr(prefix.size());
            const auto slash = rest.find('/');
            if (slash == std::string_view::npos || slash == 0) continue;
            const std::string key(rest.substr(0, slash));
            const std::string_view field = rest.substr(slash + 1);
            ScannedType& scanned = found[key][p];
            TypeMetadata& meta = scanned.metadata;
            meta.key = key;
            meta.prefix = std::string(prefix);
            if (field == "name") meta.name = std::string(value);
            else if (field == "hash") meta.hash = std::string(value);
            else if (field == "conversion") meta.conversion = std::string(value);
            else if (field == "manifest") scanned.manifest = value;
            else if (field == "manif_file") meta.manif_file = std::string(value);
            else if (warnings)
                warnings->push_back({file, {}, fmt::format("unknown metadata attribute '{}' ignored",
                                                           attribute)});
        }
    }

    std::vector<ScannedType> types;
    for (auto& [key, spellings] : found) {
        ScannedType scanned = std::move(spellings.begin()->second);
        const TypeMetadata& meta = scanned.metadata;
        if (spellings.size() > 1 && warnings)
            warnings->push_back({file, meta.name,
                                 fmt::format("metadata key '{}' appears both with and without "
                                             "'exr/'; using '{}'",
                                             key, meta.prefix)});
        if (meta.name.empty()) {
            if (warnings)
                warnings->push_back({file, {}, fmt::format("metadata key '{}' has no name; "
                                                           "ignored", key)});
            continue;
        }
        if (key.size() > 7 && warnings)
            warnings->push_back({file, meta.name,
                                 fmt::format("metadata key '{}' is longer than 7 characters", key)});
        if (scanned.manifest && meta.manif_file && warnings)
            warnings->push_back({file, meta.name,
                                 "both manifest and manif_file are given; using the embedded "
                                 "manifest"});
        for (const ScannedType& other : types)
            if (other.metadata.name == meta.name && warnings)
                warnings->push_back({file, meta.name,
                                     fmt::format("metadata keys '{}' and '{}' both name the type '{}'; "
                                                 "choose one by its key",
                                                 other.metadata.key, key, meta.name)});
        types.push_back(std::move(scanned));
    }
    return types;
}

std::string metadata_key_for(std::string_view type_name) {
    return id_to_hex(id_from_name(type_name)).substr(0, 7);
}

}  // namespace cryptomatte
