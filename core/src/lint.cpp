#include <cryptomatte/lint.h>
#include <cryptomatte/rank_image.h>
#include <cryptomatte/repack.h>
#include <cryptomatte/sequence.h>

#include "exr/part_headers.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace cryptomatte {

namespace {

constexpr std::size_t kExamples = 3;
// A manifest this many times what the pixels hold, and at least this long, is worth pruning:
// every host parses every name when it opens the file (Psyop issue 149).
constexpr std::size_t kOversizedRatio = 10;
constexpr std::size_t kOversizedNames = 1000;

// What hosts other than ours cannot read in a type's header, each with the command that
// rewrites it (docs/hosts.md). Infos: the file is right, a host is not.
void lint_hosts(const CryptomatteFile& file, const CryptomatteType& type, std::vector<Finding>& out) {
    const std::string& name = type.name();
    std::set<int> parts;
    for (const Rank& r : type.layout.ranks) parts.insert({r.id.part, r.coverage.part});
    if (!parts.empty() && *parts.rbegin() != 0) {
        const auto& headers = detail::file_headers(file).parts;
        std::vector<std::string> named;
        for (int p : parts) {
            const auto& part_name = headers[static_cast<std::size_t>(p)].name;
            named.push_back(part_name ? fmt::format("{} ({})", p, *part_name) : std::to_string(p));
        }
        out.push_back({Severity::Info, "type-outside-part-0", name,
                       fmt::format("the ranks are in part{} {}, and the Psyop Nuke gizmo and the Fusion fuse read "
                                   "only part 0; fix: cryptomatte repack (one part)",
                                   named.size() == 1 ? "" : "s", fmt::join(named, ", "))});
    }
    if (type.manifest_source == ManifestSource::Sidecar)
        out.push_back({Severity::Info, "sidecar-manifest", name,
                       fmt::format("the manifest is only in the sidecar {}, which is lost when the render moves "
                                   "without it; fix: cryptomatte repack (embeds it)",
                                   type.metadata.manif_file.value_or(type.sidecar_path.filename().string()))});
    if (const std::string kept = nuke_layer_name(name); kept != name)
        out.push_back({Severity::Info, "nuke-renamed-layer", name,
                       fmt::format("Nuke renames the layer {} to {}, so its layers and the metadata disagree; fix: "
                                   "cryptomatte repack --nuke-names",
                                   name, kept)});
}

std::string examples(const std::vector<std::string>& items, std::size_t total) {
    std::string out = fmt::format("{}", fmt::join(items, ", "));
    if (total > items.size()) out += fmt::format(", ... ({} in all)", total);
    return out;
}

void lint_manifest(const CryptomatteType& type, std::vector<Finding>& out) {
    const Manifest& manifest = *type.manifest;
    const std::string& name = type.name();
    if (type.manifest_source == ManifestSource::None) {
        out.push_back({Severity::Info, "no-manifest", name, "no manifest: names cannot be shown"});
        return;
    }
    if (manifest.exponent_fixed_count() > 0)
        out.push_back({Severity::Warning, "raw-hash-manifest", name,
                       fmt::format("{} manifest values are raw hashes, not float bits (Blender "
                                   "style); decoded with the exponent fix",
                                   manifest.exponent_fixed_count())});
    std::vector<std::string> mismatched;
    std::size_t mismatches = 0;
    for (const ManifestEntry& e : manifest.entries())
        if (e.id != id_from_name(e.name) && ++mismatches <= kExamples)
            mismatched.push_back(fmt::format("\"{}\" is {} but hashes to {}", e.name, id_to_hex(e.id),
                                             id_to_hex(id_from_name(e.name))));
    if (mismatches > 0)
        out.push_back({Severity::Warning, "manifest-id-mismatch", name,
                       fmt::format("{} names have a manifest ID that is not their hash: {}", mismatches,
                                   examples(mismatched, mismatches))});
    for (const Collision& c : manifest.collisions())
        out.push_back({Severity::Warning, "collision", name,
                       fmt::format("{} is shared by {}", id_to_hex(c.id), fmt::join(c.names, ", "))});
}

void lint_pixels(const CryptomatteFile& file, const CryptomatteType& type, const LintOptions& options,
                 int threads, std::vector<Finding>& out) {
    const RankImage ranks = read_ranks(file, type, type.data_window, threads);
    const std::string& name = type.name();
    std::set<Id> unknown;
    std::size_t over_one = 0;
    std::size_t non_finite = 0;
    std::size_t bad_exponent = 0;
    double worst = 0.0;
    std::size_t samples_with_ids = 0;  // a non-zero ID with coverage
    // An empty manifest ({}) is still a manifest: IDs in the pixels that it lacks are unknown.
    const bool check_manifest = type.manifest_source != ManifestSource::None;
    std::size_t unsorted = 0;  // as unsorted_pixels counts them (repack.h)
    IdSet held;
    Id last_held = kBackgroundId;
    for (std::size_t i = 0; i < ranks.plane_size(); ++i) {
        double sum = 0.0;
        for (std::size_t r = 1; r < ranks.rank_count(); ++r)
            if (ranks.coverages(r)[i] > ranks.coverages(r - 1)[i]) {
                ++unsorted;
                break;
            }
        for (std::size_t r = 0; r < ranks.rank_count(); ++r) {
            const float coverage = ranks.coverages(r)[i];
            const Id id = id_from_float(ranks.ids(r)[i]);
            const std::uint32_t exponent = (id >> 23) & 0xffu;
            if (!std::isfinite(coverage) || exponent == 255) {
                ++non_finite;
                continue;
            }
            sum += coverage;
            if (coverage == 0.0f || id == kBackgroundId) continue;
            ++samples_with_ids;
            if (id != last_held) {  // neighbouring samples mostly hold the same ID
                held.insert(id);
                last_held = id;
            }
            if (exponent == 0) ++bad_exponent;
            if (check_manifest && !type.manifest->contains(id)) unknown.insert(id);
        }
        if (sum > 1.0 + options.coverage_tolerance) {
            ++over_one;
            worst = std::max(worst, sum);
        }
    }
    if (non_finite > 0)
        out.push_back({Severity::Error, "non-finite", name,
                       fmt::format("{} rank samples hold a NaN or infinite ID or coverage", non_finite)});
    if (bad_exponent > 0)
        out.push_back({Severity::Warning, "denormal-id", name,
                       fmt::format("{} rank samples hold an ID with exponent 0, which no hash "
                                   "produces after the exponent fix", bad_exponent)});
    if (!unknown.empty()) {
        std::vector<std::string> shown;
        for (Id id : unknown) {
            if (shown.size() == kExamples) break;
            shown.push_back(id_to_hex(id));
        }
        out.push_back({Severity::Warning, "unknown-ids", name,
                       fmt::format("{} IDs in the pixels are not in the manifest: {}", unknown.size(),
                                   examples(shown, unknown.size()))});
    }
    // A manifest of names and not one pixel holding an ID (V-Ray renders with empty ranks exist):
    // every matte of this type is black.
    if (samples_with_ids == 0 && type.manifest && !type.manifest->empty())
        out.push_back({Severity::Warning, "no-ids-in-pixels", name,
                       fmt::format("no pixel holds an ID: every rank is 0, so the manifest's {} name{} select nothing",
                                   type.manifest->size(), type.manifest->size() == 1 ? "" : "s")});
    if (unsorted > 0)
        out.push_back({Severity::Info, "unsorted-ranks", name,
                       fmt::format("{} pixels hold their ranks out of coverage order ({:.2g}% of the data window), "
                                   "where the spec sorts them: tools that take rank 0 as the pixel's object read "
                                   "another ID there; fix: cryptomatte repack (sorts them)",
                                   unsorted, 100.0 * static_cast<double>(unsorted) /
                                                 static_cast<double>(std::max<std::size_t>(1, ranks.plane_size())))});
    if (type.manifest_source != ManifestSource::None && type.manifest->size() >= kOversizedNames &&
        type.manifest->size() >= kOversizedRatio * std::max<std::size_t>(1, held.size()))
        out.push_back({Severity::Info, "oversized-manifest", name,
                       fmt::format("the manifest names {}, and the pixels hold {} of them ({:.0f} times fewer): every "
                                   "host parses every name when it opens the file; fix: cryptomatte prune (keeps "
                                   "the names the pixels hold)",
                                   type.manifest->size(), held.size(),
                                   static_cast<double>(type.manifest->size()) /
                                       static_cast<double>(std::max<std::size_t>(1, held.size())))});
    if (over_one > 0) {
        // Cycles gives a layer behind a transparent one its coverage unreduced (measured: sums to
        // 1.12 on 10% of pixels): Blender's way, not a broken file, unless asked to be strict.
        const bool blender = file.software() == "Blender" && !options.strict;
        out.push_back({blender ? Severity::Info : Severity::Warning, "coverage-above-one", name,
                       fmt::format("{} pixels have coverage summing above 1 (up to {:.4f}){}", over_one, worst,
                                   blender ? "; expected from Blender, whose Cycles writes sums above 1 behind "
                                             "transparency"
                                           : "")});
    }
}

}  // namespace

const char* to_string(Severity severity) noexcept {
    switch (severity) {
        case Severity::Info: return "info";
        case Severity::Warning: return "warning";
        case Severity::Error: return "error";
    }
    return "unknown";
}

std::vector<Finding> lint_file(const CryptomatteFile& file, const LintOptions& options, int threads) {
    std::vector<Finding> out;
    for (const IncompletePart& part : file.incomplete_parts())
        out.push_back({Severity::Error, "incomplete", {}, incomplete_part_message(part)});
    for (const Warning& w : file.warnings()) out.push_back({Severity::Warning, "metadata", w.type, w.message});
    for (const CryptomatteType& type : file.types()) {
        const std::string& name = type.name();
        if (!type.usable())
            out.push_back({Severity::Error, type_problem_code(type.problem_kind), name, type.problem});
        // Lossy ranks and an unreadable manifest decode, with a warning, but the IDs are wrong
        // or nameless: for lint that is an error.
        for (const Warning& w : type.warnings)
            if (w.code == "lossy-compression")
                out.push_back({Severity::Error, w.code, name, w.message});
            else if (w.code == "manifest-unreadable")
                out.push_back({Severity::Error, "bad-manifest", name, w.message});
            else
                out.push_back({Severity::Warning, "warning", name, w.message});
        if (!type.layout.preview.empty())
            out.push_back({Severity::Info, "preview-layer", name,
                           fmt::format("{} preview channels (deprecated by the spec; never read as ranks), which "
                                       "Blender's compositor node reads as a rank; fix for Blender: cryptomatte "
                                       "repack --preview drop",
                                       type.layout.preview.size())});
        lint_hosts(file, type, out);
        if (type.problem_kind != TypeProblem::SidecarPath && type.manifest->unreadable_reason().empty())
            lint_manifest(type, out);
        // Rows of an incomplete part cannot be read; "incomplete" has said so.
        bool complete = true;
        for (const Rank& r : type.layout.ranks)
            for (const IncompletePart& p : file.incomplete_parts())
                complete = complete && r.id.part != p.part && r.coverage.part != p.part;
        if (type.usable() && complete) lint_pixels(file, type, options, threads, out);
    }
    std::erase_if(out, [&](const Finding& f) {
        return std::find(options.ignore.begin(), options.ignore.end(), f.code) != options.ignore.end();
    });
    return out;
}

std::vector<Finding> lint_missing_frames(const std::vector<int>& frames) {
    if (frames.empty()) return {};
    const FrameRange found = FrameRange::of(frames);
    const std::vector<int> missing = missing_frames(found);
    if (missing.empty()) return {};
    return {{Severity::Error, "missing-frames", {}, describe_missing_frames(found, missing)}};
}

std::vector<Finding> lint_rank_counts(const std::vector<int>& frames,
                                      const std::vector<std::map<std::string, std::size_t>>& ranks) {
    std::vector<Finding> out;
    std::map<std::string, std::pair<int, std::size_t>> first;  // type -> (frame, count)
    std::set<std::string> reported;
    for (std::size_t i = 0; i < ranks.size() && i < frames.size(); ++i)
        for (const auto& [type, count] : ranks[i]) {
            const auto [it, inserted] = first.emplace(type, std::make_pair(frames[i], count));
            if (inserted || it->second.second == count || !reported.insert(type).second) continue;
            out.push_back({Severity::Warning, "rank-count-changes", type,
                           fmt::format("{} ranks on frame {} but {} on frame {}", it->second.second,
                                       it->second.first, count, frames[i])});
        }
    return out;
}

}  // namespace cryptomatte
