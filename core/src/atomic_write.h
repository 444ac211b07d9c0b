// Internal: every output goes to a hidden temporary sibling first and is renamed into place,
// so a failure never leaves a half-written file under the name a person asked for.
#pragma once

#include <fmt/format.h>

#include <atomic>
#include <filesystem>
#include <unistd.h>

namespace cryptomatte::detail {

// A hidden sibling with the same extension, so writers that pick the format by extension
// (OpenImageIO) still pick the right one. Unique per process and call.
inline std::filesystem::path temporary_sibling(const std::filesystem::path& target) {
    static std::atomic<unsigned> counter{0};
    const std::filesystem::path name =
        fmt::format(".{}.tmp{}-{}{}", target.stem().string(), ::getpid(), counter++,
                    target.extension().string());
    return target.parent_path() / name;
}

}  // namespace cryptomatte::detail
