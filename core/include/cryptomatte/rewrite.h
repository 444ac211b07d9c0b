// Rewriting a Cryptomatte file into a new one with its types' manifests replaced: every part,
// channel and attribute else is kept as it is (the compressed chunks are copied, never decoded),
// so every pixel and pixel type survive bit for bit. `cryptomatte prune` is built on it: each
// type keeps only the names some pixel holds (docs/cli.md, "prune").
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/id.h>
#include <cryptomatte/manifest.h>

#include <filesystem>
#include <string>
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
    std::string type;   // a type of the file, by name
    Manifest manifest;  // what it gets
};

// Writes a copy of `file` to `output` in which each listed type has its new manifest: in the
// header where the type embeds its manifest (in every part that repeats it), else in a new
// sidecar "<output stem>.<type>.json" beside `output`, which the header's manif_file then names.
// Everything else is copied unchanged. Refused before anything is written (Error naming the
// file): an output that is one of `inputs` or the file itself, a file with missing chunks, a
// type that is not in the file or has no manifest. Written through temporaries renamed into
// place, the EXR last.
void write_with_manifests(const CryptomatteFile& file, const std::filesystem::path& output,
                          const std::vector<ManifestRewrite>& rewrites,
                          const std::vector<std::filesystem::path>& inputs = {});

}  // namespace cryptomatte
