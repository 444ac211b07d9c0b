#include "exr/compression.h"

#include <cryptomatte/error.h>

#include <cryptomatte/image_io.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace cryptomatte::detail {

namespace {

struct Known {
    const char* name;
    Imf::Compression compression;
    bool lossy;
    int lines;  // scanlines per chunk
};

constexpr Known kCompressions[] = {
    {"none", Imf::NO_COMPRESSION, false, 1},    {"rle", Imf::RLE_COMPRESSION, false, 1},
    {"zips", Imf::ZIPS_COMPRESSION, false, 1},  {"zip", Imf::ZIP_COMPRESSION, false, 16},
    {"piz", Imf::PIZ_COMPRESSION, false, 32},   {"pxr24", Imf::PXR24_COMPRESSION, true, 16},
    {"b44", Imf::B44_COMPRESSION, true, 32},    {"b44a", Imf::B44A_COMPRESSION, true, 32},
    {"dwaa", Imf::DWAA_COMPRESSION, true, 32},  {"dwab", Imf::DWAB_COMPRESSION, true, 256}};

}  // namespace

int lines_per_chunk(Imf::Compression compression) noexcept { return lines_per_chunk_of_code(compression); }

int lines_per_chunk_of_code(int code) noexcept {
    for (const Known& k : kCompressions)
        if (static_cast<int>(k.compression) == code) return k.lines;
    return 0;
}

int lines_per_chunk(const std::string& name) noexcept {
    for (const Known& k : kCompressions)
        if (name == k.name) return k.lines;
    return 0;
}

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
    const std::string choices = fmt::format("{}", fmt::join(lossless_compressions(), ", "));
    for (const Known& k : kCompressions) {
        if (name != k.name) continue;
        if (k.lossy)
            throw Error(file, {}, fmt::format("compression '{}' is lossy and would corrupt the IDs; "
                                              "use one of {}", name, choices));
        return k.compression;
    }
    throw Error(file, {}, fmt::format("unknown compression '{}'; use one of {}", name, choices));
}

}  // namespace cryptomatte::detail

namespace cryptomatte {

const std::vector<std::string>& lossless_compressions() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> out;
        for (const detail::Known& k : detail::kCompressions)
            if (!k.lossy) out.emplace_back(k.name);
        return out;
    }();
    return names;
}

}  // namespace cryptomatte
