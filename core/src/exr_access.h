// Internal: opening EXRs through OpenEXR with errors in the library's convention.
#pragma once

#include <cryptomatte/error.h>

#include <ImfMultiPartInputFile.h>

#include <filesystem>
#include <memory>

namespace cryptomatte::detail {

// Checks that `path` is a readable regular file with the EXR magic number, then opens
// it. Throws Error naming the file otherwise.
std::unique_ptr<Imf::MultiPartInputFile> open_exr(const std::filesystem::path& path);

// OpenEXR's decoder threads; 0 means all hardware threads.
int resolve_thread_count(int requested) noexcept;
void use_exr_threads(int threads);

}  // namespace cryptomatte::detail
