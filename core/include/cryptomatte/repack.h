// Repacking a Cryptomatte file into the form every host reads (docs/hosts.md): one scanline
// part holding the beauty and every type, float ranks named <Type>00.R/G/B/A, <Type>01.R/G/B/A,
// ..., sorted by coverage in every pixel, and the manifest embedded (or written as a sidecar).
// Every other channel and attribute is copied unchanged: the same names, pixel types and values.
// `cryptomatte repack` is built on it (docs/cli.md, "repack"); `cryptomatte lint` names it as the
// fix of what it repairs.
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/image.h>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace cryptomatte {

// The deprecated preview layer (<Type>.R/G/B): kept as it is, dropped (Blender's node takes it
// for a rank), or made anew from the repacked ranks in the Nuke gizmo's palette.
enum class PreviewChoice { Keep, Drop, Make };

// "keep", "drop", "make"; nullopt for anything else.
std::optional<PreviewChoice> parse_preview_choice(std::string_view text) noexcept;
const char* to_string(PreviewChoice choice) noexcept;

struct RepackOptions {
    // The type to repack (as CryptomatteFile::type takes it); the others are copied unchanged.
    // Empty: every type, each of which must then be usable.
    std::string type;
    // Manifests as sidecars "<output stem>.<type>.json" beside the output, named by manif_file,
    // instead of embedded.
    bool sidecar_manifests = false;
    PreviewChoice preview = PreviewChoice::Keep;
    // Type names as Nuke keeps them (nuke_layer_name), with keys to match.
    bool nuke_names = false;
    // Ranks written per type: the top ones, the rest dropped (and reported). 0: as many as the
    // file holds.
    int ranks = 0;
    // One of lossless_compressions(); empty: part 0's compression when it is lossless, else zip.
    std::string compression;
    // Paths that must not be written (the inputs of a batch).
    std::vector<std::filesystem::path> inputs;
};

// What repack did to one type.
struct RepackedType {
    std::string type;  // the input's name
    std::string name;  // the output's
    std::size_t ranks_in = 0;
    std::size_t ranks_out = 0;
    // Pixels whose ranks were not in order (by coverage, descending, ties to the smaller ID as an
    // unsigned 32-bit value) or held one ID twice: the output holds them sorted and joined.
    std::size_t reordered_pixels = 0;
    std::size_t names = 0;                 // in the manifest written
    std::filesystem::path sidecar;         // with RepackOptions::sidecar_manifests
    // With fewer ranks out than in (the top ones by coverage are kept, the background's ID 0 among
    // them as renderers rank it): the coverage of named IDs (any but ID 0) that no kept rank
    // holds, over the image; the most one pixel lost, and the most one ID lost in one pixel (the
    // first such pixel in row order), which is the largest difference `cryptomatte diff IN OUT`
    // reports, where it reports it.
    double dropped_coverage = 0.0;
    std::size_t dropped_pixels = 0;
    double dropped_pixel_max = 0.0;
    double dropped_id_max = 0.0;
    std::optional<std::pair<int, int>> dropped_id_max_at;  // display coordinates
    std::size_t dropped_non_finite = 0;  // dropped ranks of NaN or infinite coverage, left out above
};

struct RepackResult {
    std::vector<RepackedType> types;
    std::string compression;  // the output's
    Box data_window;          // the output's: the union of the input parts'
    int parts_in = 0;
    std::size_t channels = 0;  // the output's
    // Attributes a later part holds with another value than part 0's, which the output keeps
    // (code attribute-differs).
    Warnings warnings;
};

// The name Nuke keeps for a layer: letters, digits and '_', not starting with a digit; any other
// byte becomes '_' ("ViewLayer.CryptoObject" -> "ViewLayer_CryptoObject").
std::string nuke_layer_name(std::string_view name);

// Refuses, before any work and before any folder is made, what repack cannot write exactly
// (Error naming the file, and the type where one is at fault): an incomplete file; parts whose
// windows together span over 2^30 pixels; deep parts, mip-mapped tiles or subsampled
// channels, which one scanline part cannot hold; a type to repack that is unusable, has half-float
// ranks (their IDs are already lost) or lossy-compressed ones, or a manifest that cannot be read;
// a lossy or unknown compression; a negative rank count; two output channels or keys of one name;
// a later part without a name that repeats an earlier part's channel names; a type left as it is
// whose sidecar would not be beside the output; an output or sidecar that is the input or one of
// its sidecars.
void check_repack(const CryptomatteFile& file, const std::filesystem::path& output, const RepackOptions& options);

// Writes the repacked copy of `file` to `output` (check_repack first), a band of rows at a time,
// through temporaries renamed into place, sidecars before the EXR.
RepackResult repack(const CryptomatteFile& file, const std::filesystem::path& output,
                    const RepackOptions& options = {}, int threads = 0);

// Pixels of `type` whose ranks are not sorted by coverage (a later rank holding more than an
// earlier one), as Blender writes them: what lint reports and repack fixes.
std::size_t unsorted_pixels(const CryptomatteFile& file, const CryptomatteType& type, int threads = 0);

}  // namespace cryptomatte
