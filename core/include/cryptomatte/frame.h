// What flows between nodes: an image with named channels and metadata, plus the
// Cryptomatte types that travel with it, decoded into memory.
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/image.h>
#include <cryptomatte/writer.h>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

struct Frame {
    // Every channel that is neither a rank nor a preview channel (beauty, AOVs), and the
    // header's other string attributes.
    FloatImage image;
    std::vector<CryptomatteLayer> cryptomattes;

    // The type named `name`, or the only one when `name` is empty; throws Error listing
    // the types otherwise (like CryptomatteFile::type).
    const CryptomatteLayer& cryptomatte(std::string_view name) const;
    CryptomatteLayer* find_cryptomatte(std::string_view name) noexcept;
    // The display window of the image, or of the first type when there is no image.
    Box display_window() const noexcept;
};

struct FrameLoadOptions {
    bool image_channels = true;      // also read the non-Cryptomatte channels
    std::vector<std::string> types;  // names to load; empty: every usable type
    int threads = 0;
};

Frame load_frame(const CryptomatteFile& file, const FrameLoadOptions& options = {});

// With Cryptomatte types, writes through write_cryptomatte_exr (keys and manifests
// regenerated); without, as a plain image through write_image.
void write_frame(const std::filesystem::path& path, Frame frame,
                 const CryptomatteWriteOptions& options = {});

}  // namespace cryptomatte
