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
    exr_compression_t core;
};

constexpr Known kCompressions[] = {
    {"none", Imf::NO_COMPRESSION, false, 1, EXR_COMPRESSION_NONE},
    {"rle", Imf::RLE_COMPRESSION, false, 1, EXR_COMPRESSION_RLE},
    {"zips", Imf::ZIPS_COMPRESSION, false, 1, EXR_COMPRESSION_ZIPS},
    {"zip", Imf::ZIP_COMPRESSION, false, 16, EXR_COMPRESSION_ZIP},
    {"piz", Imf::PIZ_COMPRESSION, false, 32, EXR_COMPRESSION_PIZ},
    {"pxr24", Imf::PXR24_COMPRESSION, true, 16, EXR_COMPRESSION_PXR24},
    {"b44", Imf::B44_COMPRESSION, true, 32, EXR_COMPRESSION_B44},
    {"b44a", Imf::B44A_COMPRESSION, true, 32, EXR_COMPRESSION_B44A},
    {"dwaa", Imf::DWAA_COMPRESSION, true, 32, EXR_COMPRESSION_DWAA},
    {"dwab", Imf::DWAB_COMPRESSION, true, 256, EXR_COMPRESSION_DWAB}};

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

exr_compression_t core_compression(Imf::Compression compression) noexcept {
    for (const Known& k : kCompressions)
        if (k.compression == compression) return k.core;
    return EXR_COMPRESSION_NONE;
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

void check_lossless_compression(const std::string& name, const std::filesystem::path& output) {
    detail::lossless_compression(name, output.string());
}

}  // namespace cryptomatte
