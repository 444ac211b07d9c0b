#include "compression.h"

#include <cryptomatte/error.h>

#include <fmt/format.h>

namespace cryptomatte::detail {

namespace {

struct Known {
    const char* name;
    Imf::Compression compression;
    bool lossy;
};

constexpr Known kCompressions[] = {
    {"none", Imf::NO_COMPRESSION, false},   {"rle", Imf::RLE_COMPRESSION, false},
    {"zips", Imf::ZIPS_COMPRESSION, false}, {"zip", Imf::ZIP_COMPRESSION, false},
    {"piz", Imf::PIZ_COMPRESSION, false},   {"pxr24", Imf::PXR24_COMPRESSION, true},
    {"b44", Imf::B44_COMPRESSION, true},    {"b44a", Imf::B44A_COMPRESSION, true},
    {"dwaa", Imf::DWAA_COMPRESSION, true},  {"dwab", Imf::DWAB_COMPRESSION, true}};

}  // namespace

const char* compression_name(Imf::Compression compression) noexcept {
    for (const Known& k : kCompressions)
        if (k.compression == compression) return k.name;
    return "unknown";
}

bool is_lossy(Imf::Compression compression) noexcept {
    for (const Known& k : kCompressions)
        if (k.compression == compression) return k.lossy;
    return false;
}

bool is_lossy(const std::string& name) noexcept {
    for (const Known& k : kCompressions)
        if (name == k.name) return k.lossy;
    return false;
}

Imf::Compression lossless_compression(const std::string& name, const std::string& file) {
    for (const Known& k : kCompressions) {
        if (name != k.name) continue;
        if (k.lossy)
            throw Error(file, {}, fmt::format("compression '{}' is lossy and would corrupt the IDs; "
                                              "use none, rle, zips, zip or piz", name));
        return k.compression;
    }
    throw Error(file, {}, fmt::format("unknown compression '{}'; use none, rle, zips, zip or piz", name));
}

}  // namespace cryptomatte::detail
