#include <cryptomatte/merge.h>

#include <cryptomatte/image_io.h>

#include "exr/compression.h"
#include "exr/exr_access.h"
#include "output/rank_rewrite.h"
#include "type_name.h"

#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <unordered_map>

namespace cryptomatte {

namespace fs = std::filesystem;

std::optional<MergeMode> parse_merge_mode(std::string_view text) noexcept {
    if (text == "objects") return MergeMode::Objects;
    if (text == "tiles") return MergeMode::Tiles;
    return std::nullopt;
}

const char* to_string(MergeMode mode) noexcept { return mode == MergeMode::Tiles ? "tiles" : "objects"; }

namespace {

bool same_path(const fs::path& a, const fs::path& b) {
    return fs::absolute(a).lexically_normal() == fs::absolute(b).lexically_normal();
}

// One type's manifests joined: every name once. One name with two IDs, or one ID named twice by
// two inputs, is an Error naming both and both files (a file's own collisions stay its own).
Manifest join_manifests(const std::string& type, const std::vector<detail::RankSource>& sources) {
    Manifest joined;
    std::unordered_map<std::string, std::pair<Id, const CryptomatteFile*>> by_name;
    std::unordered_map<Id, std::pair<std::string, const CryptomatteFile*>> by_id;
    for (const detail::RankSource& s : sources) {
        if (s.type->manifest_source == ManifestSource::None) continue;
        const std::string file = s.file->path().string();
        for (const ManifestEntry& e : s.type->manifest->entries()) {
            if (const auto named = by_name.find(e.name); named != by_name.end()) {
                if (named->second.first != e.id)
                    throw Error(file, type, fmt::format("the name \"{}\" is {} here and {} in {}; the manifests "
                                                        "disagree (refused, nothing written)",
                                                        e.name, id_to_hex(e.id), id_to_hex(named->second.first),
                                                        named->second.second->path().string()));
                continue;
            }
            if (const auto held = by_id.find(e.id); held != by_id.end() && held->second.second != s.file)
                throw Error(file, type, fmt::format("the ID {} is \"{}\" here and \"{}\" in {}; the manifests "
                                                    "disagree (refused, nothing written)",
                                                    id_to_hex(e.id), e.name, held->second.first,
                                                    held->second.second->path().string()));
            by_name.emplace(e.name, std::pair(e.id, s.file));
            by_id.emplace(e.id, std::pair(e.name, s.file));
            joined.add(e.name, e.id);
        }
    }
    return joined;
}

void check_source(const CryptomatteFile& file, const CryptomatteType& t) {
    const std::string name = file.path().string();
    if (t.layout.has_half_ranks)
        throw Error(name, t.name(), "rank channels are half float: their IDs are already lost and no rewrite "
                                    "brings them back (refused, nothing written)",
                    "half-ranks");
    if (!t.usable())
        throw Error(name, t.name(), fmt::format("cannot be merged: {}", t.problem), type_problem_code(t.problem_kind));
    if (detail::is_lossy(t.compression))
        throw Error(name, t.name(), fmt::format("rank channels are stored with lossy {} compression: their IDs are "
                                                "already rounded (refused, nothing written)",
                                                t.compression));
    if (t.manifest_source != ManifestSource::None && !t.manifest->unreadable_reason().empty())
        throw Error(name, t.name(), fmt::format("its manifest cannot be read ({}); refused", t.manifest->unreadable_reason()));
}

// Everything a merge needs alive while it writes: the beauty's reader, the joined manifests and
// the rewrite that points at them.
struct MergePlan {
    std::optional<CryptomatteFile> own_beauty;  // when the beauty is none of the inputs
    detail::ExrInput beauty;
    std::vector<std::unique_ptr<Manifest>> manifests;
    std::vector<std::size_t> counts;
    std::optional<detail::RankRewrite> rewrite;
};

std::unique_ptr<MergePlan> plan_merge(const std::vector<const CryptomatteFile*>& inputs, const fs::path& beauty,
                                      const fs::path& output, const MergeOptions& options) {
    check_output_format(output, "merge", OutputContent{0, true});
    if (inputs.size() < 2)
        throw Error(output.string(), {}, fmt::format("merge takes two inputs or more, not {}", inputs.size()));
    if (options.ranks < 0) throw Error(output.string(), {}, fmt::format("--ranks {} is not a rank count", options.ranks));
    auto plan = std::make_unique<MergePlan>();
    std::vector<fs::path> protected_paths = options.protected_paths;
    const CryptomatteFile* beauty_file = nullptr;
    for (std::size_t i = 0; i < inputs.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
            if (same_path(inputs[i]->path(), inputs[j]->path()))
                throw Error(inputs[i]->path().string(), {}, "given twice: its coverage would be added to itself");
    for (const CryptomatteFile* f : inputs) {
        if (!f->incomplete_parts().empty())
            throw Error(f->path().string(), {}, incomplete_part_message(f->incomplete_parts().front()) + "; refused");
        protected_paths.push_back(f->path());
        for (const CryptomatteType& t : f->types())
            if (!t.sidecar_path.empty()) protected_paths.push_back(t.sidecar_path);
        if (!beauty_file && same_path(f->path(), beauty)) beauty_file = f;
    }
    protected_paths.push_back(beauty);
    if (!beauty_file) {
        // Any EXR: its own Cryptomatte types, if it has any, are left out like the inputs' others.
        try {
            plan->own_beauty = CryptomatteFile::open(beauty, OpenOptions{false, false, 1});
            beauty_file = &*plan->own_beauty;
        } catch (const Error& e) {
            if (e.code() != "no-cryptomatte") throw;
        }
        if (beauty_file && !beauty_file->incomplete_parts().empty())
            throw Error(beauty.string(), {}, incomplete_part_message(beauty_file->incomplete_parts().front()) + "; refused");
    }
    plan->beauty = beauty_file ? detail::open_exr(*beauty_file) : detail::open_exr(beauty);
    const Box display = detail::to_box(plan->beauty->header(0).displayWindow());
    for (const CryptomatteFile* f : inputs)
        for (const CryptomatteType& t : f->types())
            if ((options.type.empty() || t.name() == options.type) && t.display_window != display)
                throw Error(f->path().string(), t.name(), fmt::format("the display window {}x{} differs from {}'s "
                                                                      "{}x{}; renders of one shot share it",
                                                                      t.display_window.width(),
                                                                      t.display_window.height(), beauty.string(),
                                                                      display.width(), display.height()));

    // The types, in the order the inputs first hold them.
    std::vector<std::string> names;
    if (!options.type.empty()) names.push_back(options.type);
    else
        for (const CryptomatteFile* f : inputs)
            for (const CryptomatteType& t : f->types())
                if (std::find(names.begin(), names.end(), t.name()) == names.end()) names.push_back(t.name());
    detail::CopiedFile copied{beauty.string(), &*plan->beauty, {}, {}, true};
    if (beauty_file)
        for (const CryptomatteType& t : beauty_file->types()) {
            for (const Rank& r : t.layout.ranks) {
                copied.skipped_channels.insert({r.id.part, r.id.name});
                copied.skipped_channels.insert({r.coverage.part, r.coverage.name});
            }
            for (const ChannelRef& c : t.layout.preview) copied.skipped_channels.insert({c.part, c.name});
            copied.skipped_keys.push_back(t.metadata.key);
        }
    std::vector<detail::RewrittenType> types;
    for (const std::string& name : names) {
        detail::RewrittenType& out = types.emplace_back();
        for (const CryptomatteFile* f : inputs)
            if (const CryptomatteType* t = f->find_type(name)) {
                check_source(*f, *t);
                out.sources.push_back({f, t});
            }
        if (out.sources.empty())
            throw Error(output.string(), name, "no input holds this type");
        const CryptomatteType& first = *out.sources.front().type;
        for (const detail::RankSource& s : out.sources)
            if (s.type->metadata.hash != first.metadata.hash || s.type->metadata.conversion != first.metadata.conversion)
                throw Error(s.file->path().string(), name,
                            fmt::format("hashes with {}/{} where {} uses {}/{}; refused", s.type->metadata.hash,
                                        s.type->metadata.conversion, out.sources.front().file->path().string(),
                                        first.metadata.hash, first.metadata.conversion));
        out.name = name;
        out.key = first.metadata.key;
        out.hash = first.metadata.hash;
        out.conversion = first.metadata.conversion;
        std::size_t most = 0;
        for (const detail::RankSource& s : out.sources) most = std::max(most, s.type->rank_count());
        out.ranks = options.ranks > 0 ? static_cast<std::size_t>(options.ranks) : most;
        const bool named = std::any_of(out.sources.begin(), out.sources.end(), [](const detail::RankSource& s) {
            return s.type->manifest_source != ManifestSource::None;
        });
        if (named) {
            plan->manifests.push_back(std::make_unique<Manifest>(join_manifests(name, out.sources)));
            out.manifest = plan->manifests.back().get();
        }
        out.preview = options.preview == PreviewChoice::Make ? PreviewChoice::Make : PreviewChoice::Drop;
        out.background_competes = true;  // as the renderer ranked the whole render
        out.report.type = name;
        out.report.ranks_in = most;
        plan->counts.push_back(out.sources.size());
        // A type of an input under another key is still one type: its metadata is written once.
        for (const detail::RankSource& s : out.sources) copied.skipped_keys.push_back(s.type->metadata.key);
    }
    const Imf::Compression own = plan->beauty->header(0).compression();
    const Imf::Compression compression =
        !options.compression.empty() ? detail::lossless_compression(options.compression, output.string())
        : detail::is_lossy(own) || detail::lines_per_chunk(own) == 0 ? Imf::ZIP_COMPRESSION
                                                                      : own;
    plan->rewrite.emplace(std::move(copied), std::move(types),
                          options.mode == MergeMode::Tiles ? detail::RankJoin::Agree : detail::RankJoin::Add,
                          compression, options.sidecar_manifests, output, protected_paths);
    return plan;
}

}  // namespace

void check_merge(const std::vector<const CryptomatteFile*>& inputs, const fs::path& beauty, const fs::path& output,
                 const MergeOptions& options) {
    plan_merge(inputs, beauty, output, options);
}

MergeResult merge(const std::vector<const CryptomatteFile*>& inputs, const fs::path& beauty, const fs::path& output,
                  const MergeOptions& options, int threads) {
    const std::unique_ptr<MergePlan> plan = plan_merge(inputs, beauty, output, options);
    detail::RankRewrite& rewrite = *plan->rewrite;
    rewrite.write(threads);
    MergeResult result;
    for (std::size_t t = 0; t < rewrite.types().size(); ++t)
        result.types.push_back({rewrite.types()[t].name, plan->counts[t], rewrite.types()[t].report});
    result.compression = detail::compression_name(rewrite.compression());
    result.data_window = rewrite.window();
    result.channels = rewrite.channel_count();
    result.warnings = rewrite.warnings();
    return result;
}

}  // namespace cryptomatte
