// Rewriting a Cryptomatte file into a new one with its types' manifests replaced: every part,
// channel and attribute else is kept as it is (the compressed chunks are copied, never decoded),
// so every pixel and pixel type survive bit for bit. `cryptomatte prune` is built on it: each
// type keeps only the names some pixel holds (docs/cli.md, "prune").
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/id.h>
#include <cryptomatte/manifest.h>

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace cryptomatte {

// The IDs some pixel of `type` holds with a coverage other than 0, the background left out:
// one pass over the ranks, a band of rows at a time.
IdSet held_ids(const CryptomatteFile& file, const CryptomatteType& type, int threads = 0);

// The names of `manifest` whose ID is in `ids`, in manifest order. Names that share a held ID
// are all kept: the pixels cannot tell them apart.
Manifest keep_ids(const Manifest& manifest, const IdSet& ids);

struct ManifestRewrite {
    std::string key;    // a type of the file, by its metadata key (two keys may share a name)
    Manifest manifest;  // what it gets
};

// Writes a copy of `file` to `output` in which each listed type has its new manifest: in the
// header where the type embeds its manifest (in every part that repeats it, under both the
// plain and Nuke's "exr/" spelling; a manif_file beside it, which would name the old list, is
// dropped), else in a new sidecar "<output stem>.<type>.json" beside `output`, which the
// header's manif_file then names. Each part's compressed chunks are copied as they are, and its
// other attributes kept (OpenEXR's writer orders them by name and sets the version flags).
// Refused before anything is written (Error naming the file): an output that is one of
// `inputs`, the file itself or one of its sidecars; a file with missing chunks; a type that is
// not in the file or has no manifest; two new sidecars of one name. Written through temporaries
// renamed into place, the EXR last.
void write_with_manifests(const CryptomatteFile& file, const std::filesystem::path& output,
                          const std::vector<ManifestRewrite>& rewrites,
                          const std::vector<std::filesystem::path>& inputs = {});

// Pruning, frame by frame: the names each type's pixels hold are gathered over every frame
// first (held_ids of each prunable type, merged by type name), then each frame is written
// with them (prune_frame), so a sequence keeps one manifest.

// The types of `file` to prune: the one `type` names, or, when `type` is empty, every usable type
// with a manifest. Error, naming the file and the type, when there is none, or when a type to
// prune is unusable, has half-float ranks (their IDs cannot be matched to the manifest's), or a
// manifest that could not be read (pruning it would write an empty one), or the file misses
// chunks (what the pixels hold is not known).
std::vector<const CryptomatteType*> prunable_types(const CryptomatteFile& file, const std::string& type = {});

// Refuses, before any work, outputs that prune (or any rewrite) cannot write: not one per input,
// not .exr, two alike, or one of the inputs. Error naming the output.
// `command` names the writer in the messages.
void check_rewrite_outputs(const std::vector<std::filesystem::path>& inputs,
                           const std::vector<std::filesystem::path>& outputs, std::string_view command = "prune");

struct PrunedType {
    std::string type;
    std::string key;
    std::size_t names = 0;  // in the file's manifest
    std::size_t kept = 0;   // in the output's
};

// Writes `file` to `output` with each prunable type's manifest keeping the names whose ID is in
// `held[metadata key]` (write_with_manifests), and says what each type kept.
std::vector<PrunedType> prune_frame(const CryptomatteFile& file, const std::filesystem::path& output,
                                    const std::map<std::string, IdSet>& held, const std::string& type = {},
                                    const std::vector<std::filesystem::path>& inputs = {});

}  // namespace cryptomatte
