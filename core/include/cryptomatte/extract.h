// Extraction: mattes computed straight from one type's rank channels in a file and written to
// image files, with where they came from in the metadata. What `cryptomatte extract` and
// `cryptomatte decrypt` do for each frame; the nodes (Keyer, Decryptomatte) do the same on
// whole frames in memory, for the viewer and Python.
//
// Provenance metadata:
//   cryptomatteMatte/source     the file read
//   cryptomatteMatte/layer      the type
//   cryptomatteMatte/selection  the matte list (extract_matte)
//   cryptomatteMatte/name       the manifest name (one file per Decryptomatte channel)
//   decryptomatte/layer, decryptomatte/channel/<channel> = <name>  (one image of many mattes)
#pragma once

#include <cryptomatte/error.h>
#include <cryptomatte/file.h>
#include <cryptomatte/image.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/nodes/decryptomatte.h>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

// The outputs of extraction never overwrite what they read: the EXR and a sidecar manifest are
// added to `write.inputs`. Every output is checked (format, path) before any pixel is computed.

// The matte of `ids` in channel "A", written to `output`; `selection` is the matte list they
// were resolved from (MatteList::resolve, whose warnings a host shows first), for the metadata.
// Called with what extract_matte found once the matte is computed and before it is written (a
// matte that is 0 everywhere: "no pixel holds any selected ID", code "no-ids-selected"): a host
// prints the warnings, or throws to write nothing (--strict).
using BeforeWriting = std::function<void(const Warnings&)>;

void extract_matte(const CryptomatteFile& file, const CryptomatteType& type, const IdSet& ids,
                   std::string_view selection, const std::filesystem::path& output,
                   const MatteOptions& options = {}, const WriteOptions& write = {},
                   const std::optional<Box>& region = std::nullopt, int threads = 0,
                   const BeforeWriting& before_writing = {});

// An output pattern holding this token gets one file per Decryptomatte channel, the token
// replaced by the channel's stem: "mattes/{name}.png".
inline constexpr std::string_view kDecryptNameToken = "{name}";

bool is_per_channel_pattern(const std::filesystem::path& output);
// The files write_decrypt() writes: `output` itself, or one per channel for a {name} pattern.
std::vector<std::filesystem::path> decrypt_outputs(const std::filesystem::path& output,
                                                   const std::vector<DecryptChannel>& channels);

// How write_decrypt lays out one EXR of many mattes (docs/cli.md, "Layouts").
enum class DecryptLayout {
    // One part, one full-frame channel per name: what every reader (Nuke, OpenImageIO's first
    // subimage, our own) reads as one image. The default.
    Channels,
    // One part per name, named and holding a channel named as in Channels, cropped to the
    // matte's bounding box: a file and a write that cost what the mattes cover.
    Parts,
};

// What write_decrypt writes, where and how.
struct DecryptRequest {
    std::vector<DecryptChannel> channels;  // Decryptomatte::plan's
    // One image of every channel, or one file per channel for a {name} pattern.
    std::filesystem::path output;
    DecryptLayout layout = DecryptLayout::Channels;  // for one EXR of every channel
    MatteOptions matte;
    WriteOptions write;
    std::optional<Box> region;  // default: the display window
    // Who asks, for the messages: "decrypt writes 44 channels; only .exr and .tif hold them".
    std::string caller = "Decryptomatte";
};

// Writes the request's channels of `type`: into one image (Channels: an EXR written from each
// matte's box, or streamed band by band when the boxes would hold more than a budget, so that
// hundreds of full-size channels need not fit in memory; Parts: one cropped part each; PNG or
// TIFF: computed whole), or one single-channel image per channel for a {name} pattern (each
// EXR cropped to its matte's box, written in parallel). Throws Error naming the file and type
// when there is no channel ("nothing selected"), or, before any work, when the format cannot
// hold them. Returns the names whose matte is 0 everywhere when it knows them (the cropped
// outputs), each written with a one-pixel window, as EXR has no empty one.
std::vector<std::string> write_decrypt(const CryptomatteFile& file, const CryptomatteType& type,
                                       const DecryptRequest& request, int threads = 0);

}  // namespace cryptomatte
