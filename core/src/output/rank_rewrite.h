// Internal: the engine that repack and merge share. Each rewritten type's ranks come from one or
// more sources (a type of an input), joined pixel by pixel, sorted, cut to a rank count and
// written as float <Type>NN.R/G/B/A into one scanline part, with every other channel and
// attribute of one file copied unchanged (the beauty). A band of rows at a time, so memory is
// bands whatever the frame (scanline_writer.h).
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/repack.h>

#include <ImfCompression.h>
#include <ImfHeader.h>
#include <ImfMultiPartInputFile.h>
#include <ImfPixelType.h>

#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace cryptomatte::detail {

// One type of one input that a rewritten type's ranks come from.
struct RankSource {
    const CryptomatteFile* file = nullptr;
    const CryptomatteType* type = nullptr;
};

enum class RankJoin {
    // Every source's ranks at a pixel joined, one ID's coverage added (repack: one source; merge
    // --mode objects). With several sources the background's ID 0 is what the named IDs leave,
    // 1 - their sum, where any source holds it: each source's own share counts the others'
    // objects (they were held out).
    Add,
    // Each pixel from the sources whose data window holds it, which must hold the same ranks
    // there (merge --mode tiles); an Error names the first pixel in row order that differs.
    Agree,
};

struct RewrittenType {
    std::string name;  // in the output
    std::string key;
    std::string hash;
    std::string conversion;
    std::vector<RankSource> sources;
    std::size_t ranks = 0;               // written
    const Manifest* manifest = nullptr;  // null: the type has none
    // Keep copies the preview channels of sources.front() (repack); Make paints the gizmo's
    // palette from the written ranks.
    PreviewChoice preview = PreviewChoice::Drop;
    // When a pixel holds more IDs than `ranks`: the background's ID 0 competes by its coverage,
    // as renderers rank it (merge, so split renders join into the whole one), or is cut first,
    // so no named coverage makes way for it (repack --ranks).
    bool background_competes = false;
    RepackedType report;  // its figures filled by write()
};

// The file every other channel and attribute comes from.
struct CopiedFile {
    std::string name;  // in messages
    const Imf::MultiPartInputFile* exr = nullptr;
    std::set<std::pair<int, std::string>> skipped_channels;  // (part, channel): rewritten ranks, previews
    std::vector<std::string> skipped_keys;                    // metadata keys of rewritten types
    // Whether it should cover the output's window (merge's beauty): a warning says when not.
    bool covers_output = false;
};

class RankRewrite {
public:
    // Plans the output and checks everything it can before any work (Error naming the file at
    // fault): parts one scanline part cannot hold, window sizes, channel, key and name clashes,
    // sidecar paths, and the output and sidecars against `protected_paths`.
    RankRewrite(CopiedFile copied, std::vector<RewrittenType> types, RankJoin join, Imf::Compression compression,
                bool sidecar_manifests, std::filesystem::path output, const std::vector<std::filesystem::path>& protected_paths);

    // Writes the output (sidecars first, then the EXR, each through a temporary) and fills each
    // type's report.
    void write(int threads);

    const std::vector<RewrittenType>& types() const noexcept { return types_; }
    const Warnings& warnings() const noexcept { return warnings_; }
    const Box& window() const noexcept { return window_; }
    std::size_t channel_count() const noexcept;
    Imf::Compression compression() const noexcept { return compression_; }

private:
    struct CopiedChannel {
        std::string from;
        std::string to;
        Imf::PixelType type = Imf::FLOAT;
    };

    CopiedFile copied_;
    std::vector<RewrittenType> types_;
    RankJoin join_;
    Imf::Compression compression_;
    std::filesystem::path output_;
    Imf::Header header_;
    Box window_;
    std::vector<std::vector<CopiedChannel>> copied_channels_;  // by part of the copied file
    std::vector<std::pair<std::filesystem::path, std::string>> sidecars_;  // path, JSON
    Warnings warnings_;
};

// Why `header`'s part cannot go into one flat scanline part of full-resolution channels (deep,
// mip-mapped, subsampled), or empty.
std::string one_part_problem(const Imf::Header& header, int part);

}  // namespace cryptomatte::detail
