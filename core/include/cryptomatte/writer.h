// Writing Cryptomatte EXRs: the rank layers, metadata and manifest of one or more types,
// optionally beside a beauty image. The renderer and Encryptomatte both write through
// this, so keys, manifests and channel layout have one implementation.
#pragma once

#include <cryptomatte/frame.h>
#include <cryptomatte/image.h>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

enum class ChannelSuffixes {
    UpperLetters,  // .R .G .B .A (Arnold, V-Ray, Karma); the default
    LowerLetters,  // .r .g .b .a (Blender 3+)
    Words,         // .red .green .blue .alpha (Nuke, Clarisse)
};

// The spellings hosts take: "RGBA", "rgba", and "red/green/blue/alpha" (or "redgreen");
// nullopt for anything else.
std::optional<ChannelSuffixes> parse_channel_suffixes(std::string_view text) noexcept;

enum class ManifestHex {
    FloatBits,  // the spec: the bits of the pixel value (Arnold, Nuke)
    RawHash,    // the hash before the exponent fix (Blender, Cycles)
};

struct CryptomatteWriteOptions {
    ChannelSuffixes suffixes = ChannelSuffixes::UpperLetters;
    ManifestHex manifest_hex = ManifestHex::FloatBits;
    // Manifests as sidecars "<exr stem>.<type>.json" beside the EXR (Arnold's naming),
    // referenced by manif_file, instead of embedded.
    bool sidecar_manifests = false;
    // Beauty in part "rgba", each type's ranks in a part of its own.
    bool multi_part = false;
    // Ranks stored as half floats: only for testing that decoders refuse them.
    bool half_ranks = false;
    // "none", "zip", "zips", "piz", "rle"; lossy ones are refused.
    std::string compression = "zip";
    // Extra string attributes for the header (e.g. render stats).
    std::vector<std::pair<std::string, std::string>> attributes;
    // Paths that must not be overwritten (inputs).
    std::vector<std::filesystem::path> inputs;
};

// Writes `types` (all with the same windows) and, when given, `beauty` (channels R, G,
// B, A; same windows) into one EXR. Metadata keys are the first 7 hex digits of each type
// name's ID. Written through a temporary file and renamed; throws Error. Compresses on
// `threads` threads (0: every core).
void write_cryptomatte_exr(const std::filesystem::path& path,
                           const std::vector<LoadedType>& types,
                           const FloatImage* beauty = nullptr,
                           const CryptomatteWriteOptions& options = {}, int threads = 0);

// A frame: with Cryptomatte types, writes through write_cryptomatte_exr (keys and manifests
// regenerated); without, as a plain image through write_image. Never over `frame.source`, the
// file it was read from, whether or not options.inputs lists it.
void write_frame(const std::filesystem::path& path, Frame frame,
                 const CryptomatteWriteOptions& options = {}, int threads = 0);

}  // namespace cryptomatte
