// What flows between nodes: an image with named channels and metadata, plus the
// Cryptomatte types that travel with it, decoded into memory.
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/image.h>
#include <cryptomatte/manifest.h>
#include <cryptomatte/rank_image.h>

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

// A Cryptomatte type decoded into memory (Frame::cryptomattes; an UnloadedType is a type that
// could not be): its name, ranks and manifest. The ranks and manifest are loaded
// once and shared read-only, so copying a LoadedType (a node passing its input through, a
// copied Frame) copies two pointers; whatever makes new ranks or a new manifest makes new
// shared objects. Neither pointer is ever null.
struct LoadedType {
    std::string name;  // the type name, e.g. "CryptoObject"; the prefix of its rank layers too
    std::shared_ptr<const RankImage> ranks;
    std::shared_ptr<const Manifest> manifest;
};

// A LoadedType of new ranks and a new manifest, moved into shared objects: for encoders.
LoadedType make_loaded_type(std::string name, RankImage ranks, Manifest manifest = {});

// A type of the file that load_frame could not decode, and why (half-float ranks, an
// unsupported hash, an unreadable manifest, ...); a decoded one is a LoadedType.
struct UnloadedType {
    std::string name;
    std::string reason;
};

struct Frame {
    // Every channel that is neither a rank nor a preview channel of a loaded type (beauty,
    // AOVs, and the channels of unloaded types, so that nothing is lost), and the header's
    // other string attributes.
    FloatImage image;
    // The decoded types. Copying a Frame shares their ranks and manifests (see LoadedType).
    std::vector<LoadedType> cryptomattes;
    // Filled by load_frame: the types it left out, and what a host should show: the file's
    // warnings, each loaded type's, and one per unloaded type (code "type-not-loaded").
    std::vector<UnloadedType> unloaded;
    Warnings warnings;
    // The file the frame was read from (load_frame, read_image hosts), passed on by the nodes;
    // named in the errors and warnings about the frame. Empty for a frame made in memory.
    std::filesystem::path source;

    // The type named `name`, or the only one when `name` is empty; throws Error listing
    // the types otherwise (like CryptomatteFile::type), or an unloaded type's reason; the
    // Error names `source`.
    const LoadedType& cryptomatte(std::string_view name) const;
    // Where something about type `type` of this frame is: for errors and warnings.
    Location where(std::string_view type) const { return {source.string(), std::string(type)}; }
    LoadedType* find_cryptomatte(std::string_view name) noexcept;
    // The display window of the image, or of the first type when there is no image.
    Box display_window() const noexcept;
};

struct FrameLoadOptions {
    bool image_channels = true;      // also read the non-Cryptomatte channels
    std::vector<std::string> types;  // names to load (Error for an unusable one); empty: every usable type
    // Types whose ranks a host has decoded already from this file (the viewer's progressive
    // load): their ranks are shared, not decoded again.
    std::vector<LoadedType> decoded;
};

// The ranks of each type are its whole data window, overscan included.
Frame load_frame(const CryptomatteFile& file, const FrameLoadOptions& options = {}, int threads = 0);

// The names Frame::image gives the file's other channels, without reading a pixel: for a host
// to find a colour layer (colour_layers, find_beauty) before reading it.
std::vector<std::string> image_channel_names(const CryptomatteFile& file);
// Those channels of Frame::image alone (each one of image_channel_names()), over the union of
// their parts' data windows, with the header's attributes. An Error names a missing one.
FloatImage read_image_channels(const CryptomatteFile& file, const std::vector<std::string>& names, int threads = 0);

}  // namespace cryptomatte
