#include <cryptomatte/file.h>
#include "layers.h"
#include "metadata.h"
#include "near_names.h"
#include "type_name.h"

#include "exr/chunk_table.h"
#include "exr/compression.h"
#include "exr/core_context.h"
#include "exr/exr_access.h"
#include "exr/part_headers.h"

#include <fmt/format.h>

#include <algorithm>
#include <regex>
#include <map>
#include <optional>

namespace cryptomatte {

namespace {

bool is_cryptomatte_key(std::string_view name) {
    return name.starts_with("cryptomatte/") || name.starts_with("exr/cryptomatte/");
}


// A manifest that cannot be read leaves the type usable without names (a warning, code
// manifest-unreadable), as in the gizmo and Fusion. A sidecar path that leaves the image's
// folder is a security matter, not a broken manifest: the type is refused.
void load_manifest(CryptomatteType& type, const std::filesystem::path& path,
                   const std::optional<std::string_view>& embedded, int threads) {
    const std::string file = path.string();
    const auto degrade = [&](const std::string& reason) {
        type.manifest = std::make_shared<const Manifest>(Manifest::unreadable(reason));
        type.warnings.push_back({file, type.name(), reason + "; going on without names",
                                 "manifest-unreadable"});
    };
    if (embedded) {
        type.manifest_source = ManifestSource::Embedded;
        try {
            type.manifest = std::make_shared<const Manifest>(Manifest::parse(*embedded, file, type.name(), &type.warnings, threads));
        } catch (const Error& e) {
            degrade(e.reason());
        }
        return;
    }
    if (!type.metadata.manif_file) return;
    type.manifest_source = ManifestSource::Sidecar;
    if (type.metadata.manif_file->empty()) return degrade("sidecar manifest path is empty");
    try {
        type.sidecar_path = resolve_sidecar_path(path, *type.metadata.manif_file, type.name());
    } catch (const Error& e) {
        if (!type.problem.empty()) return;  // the first problem is the one reported
        type.problem_kind = TypeProblem::SidecarPath;
        type.problem = e.reason();
        return;
    }
    try {
        type.manifest = std::make_shared<const Manifest>(
            load_sidecar_manifest(type.sidecar_path, type.name(), &type.warnings, threads));
    } catch (const Error& e) {
        // The sidecar's own name matters more than the image's here.
        degrade(fmt::format("sidecar manifest {}: {}", e.file(), e.reason()));
    }
}

}  // namespace

std::string incomplete_part_message(const IncompletePart& part) {
    return fmt::format("part {} is incomplete: {} of {} chunks are missing (a render that died?)", part.part,
                       part.missing_chunks, part.chunks);
}

const char* type_problem_code(TypeProblem kind) noexcept {
    switch (kind) {
        case TypeProblem::UnsupportedHash: return "unsupported-hash";
        case TypeProblem::RankLayout: return "incomplete-ranks";
        case TypeProblem::HalfRanks: return "half-ranks";
        case TypeProblem::Window: return "bad-window";
        case TypeProblem::SidecarPath: return "bad-manifest";
        case TypeProblem::None: break;
    }
    return "unusable";
}

const char* to_string(ManifestSource source) noexcept {
    switch (source) {
        case ManifestSource::None: return "none";
        case ManifestSource::Embedded: return "embedded";
        case ManifestSource::Sidecar: return "sidecar";
    }
    return "unknown";
}

CryptomatteFile CryptomatteFile::open(const std::filesystem::path& path, const OpenOptions& options) {
    CryptomatteFile result;
    result.path_ = path;
    const detail::HeaderCheck check = detail::check_exr_file(path);
    result.core_ = detail::CoreReadContext::open(path);
    auto headers = check.openexr_only ? nullptr : detail::read_file_headers(result.core_, check);
    if (!headers) headers = detail::read_file_headers(detail::open_exr(path));
    result.read_headers(std::move(headers), options);
    if (result.core_) result.incomplete_parts_ = detail::incomplete_parts(*result.core_);
    return result;
}

CryptomatteFile CryptomatteFile::open_memory(std::string bytes, const std::filesystem::path& name,
                                             const OpenOptions& options) {
    CryptomatteFile result;
    result.path_ = name;
    result.memory_ = std::make_shared<const std::string>(std::move(bytes));
    const detail::HeaderCheck check = detail::check_exr_bytes(*result.memory_, name.string());
    result.core_ = detail::CoreReadContext::open(name, result.memory_);
    auto headers = check.openexr_only ? nullptr : detail::read_file_headers(result.core_, check);
    if (!headers) headers = detail::read_file_headers(detail::open_exr_memory(result.memory_, name.string()));
    result.read_headers(std::move(headers), options);
    return result;
}

namespace {

// Every part's string attributes (the first of each name) and channels. The values are views
// into the file's headers: a manifest of a million names is 50 MB, copied once, into its type's
// metadata.
struct Headers {
    std::vector<std::pair<std::string, std::string_view>> attributes;
    std::vector<PartChannels> parts;
};

Headers collect_headers(const detail::FileHeaders& file_headers, const std::string& file, Warnings& warnings) {
    Headers out;
    std::map<std::string_view, std::string_view> seen;
    for (std::size_t p = 0; p < file_headers.parts.size(); ++p) {
        const detail::PartHeader& header = file_headers.parts[p];
        for (const auto& [name, value] : header.strings) {
            // Multi-part writers repeat the metadata in every part: keep the first.
            const auto [where, inserted] = seen.emplace(name, value);
            if (inserted) out.attributes.emplace_back(name, value);
            // Each part has its own name, type and view; only Cryptomatte metadata must agree.
            else if (where->second != value && is_cryptomatte_key(name))
                warnings.push_back({file, {}, fmt::format("attribute '{}' differs between parts; using part 0's",
                                                          name)});
        }
        PartChannels channels{static_cast<int>(p), header.name.value_or(std::string()), {}};
        for (const detail::PartChannel& c : header.channels) channels.channels.emplace_back(c.name, c.type);
        out.parts.push_back(std::move(channels));
    }
    return out;
}

// The first problem found is the one reported.
void fail(CryptomatteType& type, TypeProblem kind, std::string reason) {
    if (!type.problem.empty()) return;
    type.problem = std::move(reason);
    type.problem_kind = kind;
}

// Windows, compression and sampling of the parts that hold the type's rank channels.
void check_rank_parts(CryptomatteType& type, const detail::FileHeaders& headers, const std::string& file) {
    const detail::PartHeader& first = headers.parts[type.layout.ranks.front().id.part];
    type.display_window = first.display_window;
    type.compression = detail::compression_name(first.compression);
    // Multi-part files may compress each part differently: any lossy one corrupts IDs.
    std::optional<Imf::Compression> lossy;
    for (const Rank& rank : type.layout.ranks)
        for (const ChannelRef* ref : {&rank.id, &rank.coverage}) {
            const detail::PartHeader& header = headers.parts[ref->part];
            if (!lossy && detail::is_lossy(header.compression)) lossy = header.compression;
            type.data_window = type.data_window.united(header.data_window);
            if (header.display_window != type.display_window)
                fail(type, TypeProblem::Window, "rank channels lie in parts with different display windows");
            for (const detail::PartChannel& c : header.channels)
                if (c.name == ref->name && (c.x_sampling != 1 || c.y_sampling != 1))
                    fail(type, TypeProblem::RankLayout, fmt::format("rank channel {} is subsampled", ref->name));
        }
    if (lossy)
        type.warnings.push_back({file, type.name(),
                                 fmt::format("rank channels use lossy {} compression, which corrupts IDs",
                                             detail::compression_name(*lossy)),
                                 "lossy-compression"});
    const long long pixels = static_cast<long long>(type.data_window.width()) * type.data_window.height();
    if (pixels > detail::kMaxPixels)
        fail(type, TypeProblem::Window, fmt::format("data window {}x{} is too large to decode",
                                                    type.data_window.width(), type.data_window.height()));
}

CryptomatteType describe_type(ScannedType scanned, const Headers& headers, const detail::FileHeaders& exr,
                              const OpenOptions& options, const std::filesystem::path& path) {
    const std::string file = path.string();
    CryptomatteType type;
    type.metadata = std::move(scanned.metadata);
    type.manifest = std::make_shared<const Manifest>();
    if (auto reason = type.metadata.unsupported_reason(); !reason.empty())
        fail(type, TypeProblem::UnsupportedHash, std::move(reason));
    try {
        type.layout = find_rank_layout(headers.parts, type.name(), file);
    } catch (const Error& e) {
        fail(type, TypeProblem::RankLayout, e.reason());
    }
    if (!type.layout.ranks.empty()) check_rank_parts(type, exr, file);
    if (type.layout.has_half_ranks && type.problem.empty()) {
        if (options.allow_half_ranks)
            type.warnings.push_back({file, type.name(),
                                     "rank channels are half float; IDs may not match (decoding anyway, as asked)",
                                     "half-ranks"});
        else
            fail(type, TypeProblem::HalfRanks, "rank channels are half float, so IDs cannot be matched "
                                               "exactly; allow half ranks explicitly to decode them anyway");
    }
    if (options.load_manifests) load_manifest(type, path, scanned.manifest, options.threads);
    else if (scanned.manifest) type.metadata.manifest = std::string(*scanned.manifest);
    return type;
}

// The types whose rank channels ("<Type>00.R", "<Type>01.g", "<Type>00.red", ...) the parts
// hold, by name, in the order first seen: what a file whose metadata was stripped still has.
std::vector<std::string> rank_like_types(const Headers& headers) {
    static const std::regex rank(R"(^(.+?)(\d{2})\.(R|G|B|A|r|g|b|a|red|green|blue|alpha)$)");
    std::vector<std::string> names;
    for (const PartChannels& part : headers.parts)
        for (const auto& [channel, type] : part.channels) {
            std::smatch m;
            if (!std::regex_match(channel, m, rank) || m[2] != "00") continue;
            if (std::find(names.begin(), names.end(), m[1].str()) == names.end()) names.push_back(m[1].str());
        }
    return names;
}

}  // namespace

void CryptomatteFile::read_headers(std::shared_ptr<const detail::FileHeaders> file_headers,
                                   const OpenOptions& options) {
    const std::string file = path_.string();
    headers_ = std::move(file_headers);
    const detail::FileHeaders& exr = *headers_;
    part_count_ = static_cast<int>(exr.parts.size());
    const Headers headers = collect_headers(exr, file, warnings_);
    for (const auto& [key, value] : headers.attributes) {
        if (key == "BlenderMultiChannel") software_ = "Blender";
        else if (key == "Software" && software_.empty()) software_ = value.starts_with("Blender") ? "Blender" : std::string(value);
    }
    for (ScannedType& scanned : scan_metadata(headers.attributes, file, &warnings_))
        types_.push_back(describe_type(std::move(scanned), headers, exr, options, path_));
    if (!types_.empty()) return;
    const std::vector<std::string> found = rank_like_types(headers);
    if (found.empty())
        throw Error(file, {}, "no Cryptomatte metadata (cryptomatte/<key>/name) in any part", "no-cryptomatte");
    if (options.load_manifests)
        throw Error(file, {},
                    fmt::format("no Cryptomatte metadata (cryptomatte/<key>/name) in any part, but rank channels of "
                                "{} are there ({}00.R, ...): --no-manifest decodes them, the spec's hash assumed and "
                                "names hashed",
                                or_list(found), found.front()),
                    "no-cryptomatte");
    // Metadata stripped, ranks kept: decoded as the spec's MurmurHash3 types, without names.
    for (const std::string& name : found) {
        TypeMetadata meta;
        meta.key = metadata_key_for(name);
        meta.prefix = "cryptomatte/";
        meta.name = name;
        meta.hash = "MurmurHash3_32";
        meta.conversion = "uint32_to_float32";
        types_.push_back(describe_type({std::move(meta), std::nullopt}, headers, exr, options, path_));
        types_.back().warnings.push_back({file, name,
                                          "no Cryptomatte metadata: decoded from its rank channels, assuming the "
                                          "spec's MurmurHash3_32 IDs",
                                          "no-metadata"});
    }
}

const CryptomatteType* CryptomatteFile::find_type(std::string_view name) const noexcept {
    for (const CryptomatteType& t : types_)
        if (t.name() == name) return &t;
    for (const CryptomatteType& t : types_)
        if (t.metadata.key == name) return &t;
    return nullptr;
}

const CryptomatteType& CryptomatteFile::type(std::string_view name) const {
    const CryptomatteType* found = nullptr;
    // Two metadata keys may name the same type: those are listed, and chosen, by key.
    const auto named = [this](const std::string& n) {
        return std::count_if(types_.begin(), types_.end(), [&](const CryptomatteType& t) { return t.name() == n; });
    };
    if (name.empty()) {
        if (types_.size() == 1) found = &types_.front();
    } else {
        for (const CryptomatteType& t : types_)
            if (t.metadata.key == name) found = &t;
        if (!found) {
            std::vector<std::string> names;
            for (const CryptomatteType& t : types_) names.push_back(t.name());
            if (const auto at = match_type_name(name, names, path_.string())) {
                found = &types_[*at];
                if (named(found->name()) > 1)
                    throw UnknownType(path_.string(), std::string(name),
                                      fmt::format("{} types have this name; choose one by its metadata key",
                                                  named(found->name())));
            }
        }
    }
    if (!found) {
        std::string names;
        for (const CryptomatteType& t : types_)
            names += (names.empty() ? "" : ", ") +
                     (named(t.name()) > 1 ? fmt::format("{} (key {})", t.name(), t.metadata.key) : t.name());
        if (name.empty())
            throw UnknownType(path_.string(), {},
                              fmt::format("the file holds {} Cryptomatte types; choose one of: {}",
                                          types_.size(), names));
        std::vector<std::string> plain;
        for (const CryptomatteType& t : types_) plain.push_back(t.name());
        throw no_such_type(path_.string(), name, plain, names);
    }
    require_usable(*this, *found);
    return *found;
}

void require_usable(const CryptomatteFile& file, const CryptomatteType& type) {
    if (!type.usable()) throw UnusableType(file.path().string(), type.name(), type.problem, type.problem_kind);
}

}  // namespace cryptomatte

namespace cryptomatte::detail {

const FileHeaders& file_headers(const CryptomatteFile& file) noexcept { return *file.headers_; }

}  // namespace cryptomatte::detail
