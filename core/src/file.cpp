#include <cryptomatte/file.h>

#include "chunk_table.h"
#include "compression.h"
#include "exr_access.h"

#include <ImfChannelList.h>
#include <ImfHeader.h>
#include <ImfStringAttribute.h>

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <optional>

namespace cryptomatte {

namespace {

ChannelType channel_type(Imf::PixelType type) {
    switch (type) {
        case Imf::HALF: return ChannelType::Half;
        case Imf::FLOAT: return ChannelType::Float;
        default: return ChannelType::UInt;
    }
}

bool is_cryptomatte_key(std::string_view name) {
    return name.starts_with("cryptomatte/") || name.starts_with("exr/cryptomatte/");
}

Box to_box(const Imath::Box2i& b) { return Box{b.min.x, b.min.y, b.max.x, b.max.y}; }

Box unite(const Box& a, const Box& b) {
    if (a.empty()) return b;
    return Box{std::min(a.xmin, b.xmin), std::min(a.ymin, b.ymin), std::max(a.xmax, b.xmax),
               std::max(a.ymax, b.ymax)};
}

void load_manifest(CryptomatteType& type, const std::filesystem::path& path) {
    const std::string file = path.string();
    try {
        if (type.metadata.manifest) {
            type.manifest_source = ManifestSource::Embedded;
            type.manifest = std::make_shared<const Manifest>(
                Manifest::parse(*type.metadata.manifest, file, type.name(), &type.warnings));
        } else if (type.metadata.manif_file) {
            type.manifest_source = ManifestSource::Sidecar;
            type.sidecar_path = resolve_sidecar_path(path, *type.metadata.manif_file, type.name());
            type.manifest = std::make_shared<const Manifest>(
                load_sidecar_manifest(type.sidecar_path, type.name(), &type.warnings));
        }
    } catch (const Error& e) {
        if (!type.problem.empty()) return;  // the first problem is the one reported
        // The sidecar's own name matters more than the image's here.
        type.problem_kind = TypeProblem::Manifest;
        type.problem = e.file() == file || e.file().empty()
                           ? e.reason()
                           : fmt::format("sidecar manifest {}: {}", e.file(), e.reason());
    }
}

}  // namespace

std::string incomplete_part_message(const IncompletePart& part) {
    return fmt::format("part {} is incomplete: {} of {} chunks are missing (a render that died?)", part.part,
                       part.missing_chunks, part.chunks);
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
    result.read_headers(detail::open_exr(path), options);
    result.incomplete_parts_ = detail::incomplete_parts(path);
    return result;
}

CryptomatteFile CryptomatteFile::open_memory(std::string bytes, const std::filesystem::path& name,
                                             const OpenOptions& options) {
    CryptomatteFile result;
    result.path_ = name;
    result.memory_ = std::make_shared<const std::string>(std::move(bytes));
    result.read_headers(detail::open_exr_memory(result.memory_, name.string()), options);
    return result;
}

void CryptomatteFile::read_headers(const detail::ExrInput& exr, const OpenOptions& options) {
    const std::filesystem::path& path = path_;
    const std::string file = path.string();
    CryptomatteFile& result = *this;
    result.part_count_ = exr->parts();

    std::vector<std::pair<std::string, std::string>> attributes;
    std::map<std::string, std::string> seen;
    std::vector<PartChannels> parts;
    for (int p = 0; p < exr->parts(); ++p) {
        const Imf::Header& header = exr->header(p);
        for (auto it = header.begin(); it != header.end(); ++it) {
            const auto* text = dynamic_cast<const Imf::StringAttribute*>(&it.attribute());
            if (!text) continue;
            // Multi-part writers repeat the metadata in every part: keep the first.
            const auto [where, inserted] = seen.emplace(it.name(), text->value());
            if (inserted) attributes.emplace_back(it.name(), text->value());
            // Each part has its own name, type and view; only Cryptomatte metadata must agree.
            else if (where->second != text->value() && is_cryptomatte_key(it.name()))
                result.warnings_.push_back({file, {}, fmt::format("attribute '{}' differs between "
                                                                  "parts; using part 0's", it.name())});
        }
        PartChannels channels{p, header.hasName() ? header.name() : std::string(), {}};
        for (auto c = header.channels().begin(); c != header.channels().end(); ++c)
            channels.channels.emplace_back(c.name(), channel_type(c.channel().type));
        parts.push_back(std::move(channels));
    }

    for (TypeMetadata& meta : scan_metadata(attributes, file, &result.warnings_)) {
        CryptomatteType type;
        type.metadata = std::move(meta);
        type.manifest = std::make_shared<const Manifest>();
        // The first problem found is the one reported.
        const auto fail = [&type](TypeProblem kind, std::string reason) {
            if (!type.problem.empty()) return;
            type.problem = std::move(reason);
            type.problem_kind = kind;
        };
        if (auto reason = type.metadata.unsupported_reason(); !reason.empty())
            fail(TypeProblem::UnsupportedHash, std::move(reason));
        try {
            type.layout = find_rank_layout(parts, type.name(), file);
        } catch (const Error& e) {
            fail(TypeProblem::RankLayout, e.reason());
        }

        if (!type.layout.ranks.empty()) {
            const Imf::Header& first = exr->header(type.layout.ranks.front().id.part);
            type.display_window = to_box(first.displayWindow());
            type.compression = detail::compression_name(first.compression());
            // Multi-part files may compress each part differently: any lossy one corrupts IDs.
            std::optional<Imf::Compression> lossy;
            for (const Rank& rank : type.layout.ranks)
                for (const ChannelRef* ref : {&rank.id, &rank.coverage}) {
                    const Imf::Header& header = exr->header(ref->part);
                    if (!lossy && detail::is_lossy(header.compression())) lossy = header.compression();
                    type.data_window = unite(type.data_window, to_box(header.dataWindow()));
                    if (to_box(header.displayWindow()) != type.display_window)
                        fail(TypeProblem::Window, "rank channels lie in parts with different display windows");
                    for (auto c = header.channels().begin(); c != header.channels().end(); ++c)
                        if (c.name() == ref->name &&
                            (c.channel().xSampling != 1 || c.channel().ySampling != 1))
                            fail(TypeProblem::RankLayout, fmt::format("rank channel {} is subsampled", ref->name));
                }
            if (lossy)
                type.warnings.push_back({file, type.name(),
                                         fmt::format("rank channels use lossy {} compression, "
                                                     "which corrupts IDs",
                                                     detail::compression_name(*lossy)),
                                         "lossy-compression"});
            const long long pixels =
                static_cast<long long>(type.data_window.width()) * type.data_window.height();
            if (pixels > detail::kMaxPixels)
                fail(TypeProblem::Window, fmt::format("data window {}x{} is too large to decode",
                                                      type.data_window.width(), type.data_window.height()));
        }
        if (type.layout.has_half_ranks && type.problem.empty()) {
            if (options.allow_half_ranks)
                type.warnings.push_back({file, type.name(),
                                         "rank channels are half float; IDs may not match "
                                         "(decoding anyway, as asked)",
                                         "half-ranks"});
            else
                fail(TypeProblem::HalfRanks, "rank channels are half float, so IDs cannot be matched "
                                             "exactly (allow them explicitly to decode anyway)");
        }
        if (options.load_manifests) load_manifest(type, path);
        result.types_.push_back(std::move(type));
    }

    if (result.types_.empty())
        throw Error(file, {}, "no Cryptomatte metadata (cryptomatte/<key>/name) in any part");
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
    if (!found->usable()) throw UnusableType(path_.string(), found->name(), found->problem, found->problem_kind);
    return *found;
}

}  // namespace cryptomatte
