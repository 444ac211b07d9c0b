// Reading and writing plain images: float EXR through OpenEXR, other formats (PNG, TIFF, ...) through
// OpenImageIO. Writes go to a temporary file beside the target and are renamed into
// place, so a failure never leaves a half-written output.
#pragma once

#include <cryptomatte/image.h>

#include <filesystem>
#include <vector>

namespace cryptomatte {

// Reads every channel of an image as float: EXR through OpenEXR (the first part, with
// its windows and string attributes), anything else through OpenImageIO.
FloatImage read_image(const std::filesystem::path& path);

struct WriteOptions {
    // Outputs that must not be overwritten (the inputs); refused with an Error.
    std::vector<std::filesystem::path> inputs;
};

// Throws the Error write_image() would for an output that cannot be written (an input,
// a directory, a missing folder), so hosts can refuse it before doing the work.
void check_output_path(const std::filesystem::path& path, const WriteOptions& options = {});

// The whole display window is written; pixels outside `image.window` are 0.
void write_image(const std::filesystem::path& path, const FloatImage& image,
                 const WriteOptions& options = {});

}  // namespace cryptomatte
