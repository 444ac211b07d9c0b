// Merging renders of one shot into one Cryptomatte file: objects split between renders (holdouts),
// or parts of the frame (tiles). The output has the form repack writes (repack.h): one scanline
// part, float ranks <Type>NN.R/G/B/A sorted in every pixel, the joined manifest embedded (or a
// sidecar), and the beauty's channels and attributes unchanged. `cryptomatte merge` is built on it
// (docs/cli.md, "merge"); `cryptomatte diff WHOLE OUT` is the proof.
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/repack.h>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

enum class MergeMode {
    // Renders whose objects were split between them: per pixel, the rank lists are joined, one
    // ID's coverage added, then sorted and cut to the rank count. The background's ID 0 is what
    // the named IDs leave (1 - their sum), where any input holds it: each render's own background
    // counts the objects held out of it.
    Objects,
    // Renders of parts of the frame: the data windows are joined, and where they overlap every
    // input must hold the same ranks, or the merge fails naming the first pixel that differs.
    Tiles,
};

// "objects", "tiles"; nullopt for anything else.
std::optional<MergeMode> parse_merge_mode(std::string_view text) noexcept;
const char* to_string(MergeMode mode) noexcept;

struct MergeOptions {
    MergeMode mode = MergeMode::Objects;
    // The type to merge (by name); empty: every type some input holds. Only merged types are
    // written: the beauty's other types are left out.
    std::string type;
    // Ranks written per type: 0 for the most any input holds.
    int ranks = 0;
    bool sidecar_manifests = false;
    // Drop (the inputs' previews are partial) or Make (the gizmo's palette from the merged ranks).
    PreviewChoice preview = PreviewChoice::Drop;
    // One of lossless_compressions(); empty: the beauty's part 0 compression when lossless, else zip.
    std::string compression;
    // Paths that must not be written (a batch's inputs).
    std::vector<std::filesystem::path> protected_paths;
};

struct MergedType {
    std::string type;
    std::size_t inputs = 0;  // the inputs holding it
    RepackedType figures;    // ranks out, names, sidecar, dropped coverage
};

struct MergeResult {
    std::vector<MergedType> types;
    std::string compression;
    Box data_window;
    std::size_t channels = 0;
    Warnings warnings;
};

// Writes the merge of `inputs` (two or more) to `output`, with every channel and attribute that is
// no Cryptomatte type's from the EXR `beauty` (one of the inputs, or any other EXR). Refused before
// anything is written (Error naming the files): fewer than two inputs; display windows that differ;
// a type no input holds; a type that is unusable, has half-float or lossy ranks, or an unreadable
// manifest in any input; another hash or conversion for one type; manifests that disagree (one
// name with two IDs, or two names of one ID in different inputs, naming both and both files); and
// what repack refuses of the beauty. In tiles mode, inputs that differ where they overlap fail
// while writing, and nothing is left behind.
MergeResult merge(const std::vector<const CryptomatteFile*>& inputs, const std::filesystem::path& beauty,
                  const std::filesystem::path& output, const MergeOptions& options = {}, int threads = 0);

// The same checks alone, before any work: for a batch that checks every frame first.
void check_merge(const std::vector<const CryptomatteFile*>& inputs, const std::filesystem::path& beauty,
                 const std::filesystem::path& output, const MergeOptions& options = {});

}  // namespace cryptomatte
