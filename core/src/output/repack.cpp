#include <cryptomatte/repack.h>

#include <cryptomatte/image_io.h>
#include <cryptomatte/parallel.h>

#include "exr/compression.h"
#include "exr/exr_access.h"
#include "exr/rank_reader.h"
#include "metadata.h"
#include "output/rank_rewrite.h"
#include "type_name.h"

#include <fmt/format.h>

#include <algorithm>
#include <mutex>
#include <set>

namespace cryptomatte {

namespace fs = std::filesystem;

std::optional<PreviewChoice> parse_preview_choice(std::string_view text) noexcept {
    if (text == "keep") return PreviewChoice::Keep;
    if (text == "drop") return PreviewChoice::Drop;
    if (text == "make") return PreviewChoice::Make;
    return std::nullopt;
}

const char* to_string(PreviewChoice choice) noexcept {
    switch (choice) {
        case PreviewChoice::Keep: return "keep";
        case PreviewChoice::Drop: return "drop";
        case PreviewChoice::Make: return "make";
    }
    return "keep";
}

std::string nuke_layer_name(std::string_view name) {
    std::string kept(name);
    for (char& c : kept)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) c = '_';
    if (kept.empty() || (kept[0] >= '0' && kept[0] <= '9')) kept.insert(kept.begin(), '_');
    return kept;
}

namespace {

Imf::Compression chosen_compression(const CryptomatteFile& file, const Imf::Header& first,
                                    const RepackOptions& options) {
    if (!options.compression.empty()) return detail::lossless_compression(options.compression, file.path().string());
    const Imf::Compression own = first.compression();
    return detail::is_lossy(own) || detail::lines_per_chunk(own) == 0 ? Imf::ZIP_COMPRESSION : own;
}

std::vector<const CryptomatteType*> types_to_repack(const CryptomatteFile& file, const RepackOptions& options) {
    const std::string name = file.path().string();
    std::vector<const CryptomatteType*> types;
    if (!options.type.empty()) types.push_back(&file.type(options.type));
    else
        for (const CryptomatteType& t : file.types()) types.push_back(&t);
    for (const CryptomatteType* t : types) {
        if (t->layout.has_half_ranks)
            throw Error(name, t->name(), "rank channels are half float: their IDs are already lost and no rewrite "
                                         "brings them back; re-render with float ranks (refused, nothing written)",
                        "half-ranks");
        if (!t->usable())
            throw Error(name, t->name(), fmt::format("cannot be repacked: {}{}", t->problem,
                                                     options.type.empty() ? "; name another type with -l to copy "
                                                                            "this one unchanged"
                                                                          : ""),
                        type_problem_code(t->problem_kind));
        if (detail::is_lossy(t->compression))
            throw Error(name, t->name(), fmt::format("rank channels are stored with lossy {} compression: their IDs "
                                                     "are already rounded (refused, nothing written)",
                                                     t->compression));
        if (t->manifest_source != ManifestSource::None && !t->manifest->unreadable_reason().empty())
            throw Error(name, t->name(), fmt::format("its manifest cannot be read ({}): repacking would write an "
                                                     "empty one; refused",
                                                     t->manifest->unreadable_reason()));
    }
    return types;
}

std::vector<fs::path> protected_paths(const CryptomatteFile& file, std::vector<fs::path> paths) {
    paths.push_back(file.path());
    for (const CryptomatteType& t : file.types())
        if (!t.sidecar_path.empty()) paths.push_back(t.sidecar_path);
    return paths;
}

// The rewrite of `file` that repack writes, planned and checked: nothing is written yet.
detail::RankRewrite plan_repack(const CryptomatteFile& file, const detail::ExrInput& in, const fs::path& output,
                                const RepackOptions& options) {
    const std::string name = file.path().string();
    check_output_format(output, "repack", OutputContent{0, true});
    if (!file.incomplete_parts().empty())
        throw Error(name, {}, incomplete_part_message(file.incomplete_parts().front()) + "; refused");
    if (options.ranks < 0) throw Error(name, {}, fmt::format("--ranks {} is not a rank count", options.ranks));
    const Imf::Compression compression = chosen_compression(file, in->header(0), options);

    detail::CopiedFile copied{name, &*in, {}, {}};
    std::vector<detail::RewrittenType> types;
    std::set<std::string> keys;
    for (const CryptomatteType* t : types_to_repack(file, options)) {
        detail::RewrittenType& out = types.emplace_back();
        out.name = options.nuke_names ? nuke_layer_name(t->name()) : t->name();
        out.key = out.name == t->name() ? t->metadata.key : metadata_key_for(out.name);
        out.hash = t->metadata.hash;
        out.conversion = t->metadata.conversion;
        out.sources = {{&file, t}};
        out.ranks = options.ranks > 0 ? static_cast<std::size_t>(options.ranks) : t->rank_count();
        if (t->manifest_source != ManifestSource::None) out.manifest = t->manifest.get();
        out.preview = options.preview;
        out.report.type = t->name();
        out.report.ranks_in = t->rank_count();
        keys.insert(out.key);
        // Its rank and preview channels are rewritten, not copied.
        for (const Rank& r : t->layout.ranks) {
            copied.skipped_channels.insert({r.id.part, r.id.name});
            copied.skipped_channels.insert({r.coverage.part, r.coverage.name});
        }
        for (const ChannelRef& c : t->layout.preview) copied.skipped_channels.insert({c.part, c.name});
        copied.skipped_keys.push_back(t->metadata.key);
    }
    // The types left as they are keep their channels, metadata and sidecars.
    for (const CryptomatteType& t : file.types()) {
        if (std::find(copied.skipped_keys.begin(), copied.skipped_keys.end(), t.metadata.key) !=
            copied.skipped_keys.end())
            continue;
        if (!keys.insert(t.metadata.key).second)
            throw Error(name, t.name(), fmt::format("two types would have the metadata key {}", t.metadata.key));
        if (t.manifest_source == ManifestSource::Sidecar &&
            fs::absolute(output).parent_path().lexically_normal() !=
                fs::absolute(file.path()).parent_path().lexically_normal())
            throw Error(name, t.name(), fmt::format("the type is copied as it is, and its sidecar manifest {} would "
                                                    "not be beside {}; repack it too, or write beside the input",
                                                    t.metadata.manif_file.value_or(""), output.string()));
    }
    return detail::RankRewrite(std::move(copied), std::move(types), detail::RankJoin::Add, compression,
                               options.sidecar_manifests, output, protected_paths(file, options.inputs));
}

}  // namespace

void check_repack(const CryptomatteFile& file, const fs::path& output, const RepackOptions& options) {
    plan_repack(file, detail::open_exr(file), output, options);
}

RepackResult repack(const CryptomatteFile& file, const fs::path& output, const RepackOptions& options, int threads) {
    const detail::ExrInput in = detail::open_exr(file);
    detail::RankRewrite rewrite = plan_repack(file, in, output, options);
    rewrite.write(threads);
    RepackResult result;
    for (const detail::RewrittenType& t : rewrite.types()) result.types.push_back(t.report);
    result.warnings = rewrite.warnings();
    result.compression = detail::compression_name(rewrite.compression());
    result.data_window = rewrite.window();
    result.parts_in = in->parts();
    result.channels = rewrite.channel_count();
    return result;
}

std::size_t unsorted_pixels(const CryptomatteFile& file, const CryptomatteType& type, int threads) {
    require_usable(file, type);
    detail::RankReader reader(file, type, threads);
    std::size_t unsorted = 0;
    std::mutex mutex;
    reader.for_each_block(type.data_window.ymin, type.data_window.ymax, [&](int y0, int y1) {
        parallel_for(y0, y1 + 1, threads, [&](int from, int to) {
            std::size_t found = 0;
            for (int y = from; y < to; ++y)
                for (int x = 0; x < reader.width(); ++x)
                    for (std::size_t r = 1; r < reader.rank_count(); ++r)
                        if (reader.coverages(r, y)[x] > reader.coverages(r - 1, y)[x]) {
                            ++found;
                            break;
                        }
            const std::lock_guard lock(mutex);
            unsorted += found;
        }, 4);
    });
    return unsorted;
}

}  // namespace cryptomatte
