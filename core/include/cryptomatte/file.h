// An opened Cryptomatte EXR: every type in every part, with its rank channels and
// manifest. Opening reads headers (and manifests) only; pixels are read on demand by
// compute_mattes() and pick(), which touch only the rank channels of one type.
#pragma once

#include <cryptomatte/error.h>
#include <cryptomatte/image.h>
#include <cryptomatte/manifest.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

// The rank channels of a type: which channels hold its ranked ID/coverage pairs.
enum class ChannelType { UInt, Half, Float };
const char* to_string(ChannelType type) noexcept;

// One channel of one part of the file.
struct ChannelRef {
    int part = 0;
    std::string name;
    ChannelType type = ChannelType::Float;
};

struct Rank {
    ChannelRef id;
    ChannelRef coverage;
};

struct RankLayout {
    std::vector<Rank> ranks;                  // rank 0 first
    std::vector<std::string> rank_layers;     // EXR layers of the ranks, e.g. "CryptoObject00"
    std::vector<ChannelRef> preview;          // the un-numbered <name>.rgb(a), never a rank
    bool has_half_ranks = false;
};

// A type's header metadata: cryptomatte/<key>/{name,hash,conversion,manifest,manif_file}, also
// under Nuke's "exr/" prefix.
struct TypeMetadata {
    std::string key;     // as found in the header, never derived
    std::string prefix;  // "cryptomatte/" or "exr/cryptomatte/"
    std::string name;
    std::string hash;
    std::string conversion;
    // The embedded JSON, kept only when the file is opened without loading manifests
    // (OpenOptions::load_manifests false): else it is parsed into CryptomatteType::manifest,
    // with manifest_source Embedded, and not kept twice (50 MB for a million names).
    std::optional<std::string> manifest;
    std::optional<std::string> manif_file;  // sidecar path, relative to the EXR

    // Empty when supported, else why not ("unsupported hash 'md5' ...").
    std::string unsupported_reason() const;
};

struct OpenOptions {
    // Half-float IDs cannot be matched reliably; refuse them unless asked.
    bool allow_half_ranks = false;
    bool load_manifests = true;
    // Threads a large manifest is parsed with (Manifest::parse); 0: every core.
    int threads = 0;
};

enum class ManifestSource { None, Embedded, Sidecar };

// What kind of problem makes a type unusable, for tools that grade them (lint).
// (An unreadable manifest is no problem: the type goes on without names, with a warning.)
enum class TypeProblem { None, UnsupportedHash, RankLayout, HalfRanks, Window, SidecarPath };
const char* to_string(ManifestSource source) noexcept;
// The stable code of a kind of problem: "unsupported-hash", "half-ranks", ...
const char* type_problem_code(TypeProblem kind) noexcept;

// A type asked for that cannot be decoded: the Error CryptomatteFile::type throws, its code the
// problem's (type_problem_code), hinting at the host's way round half ranks.
class UnusableType : public Error {
public:
    UnusableType(std::string file, std::string type, std::string reason, TypeProblem kind)
        : Error(std::move(file), std::move(type), std::move(reason), type_problem_code(kind),
                kind == TypeProblem::HalfRanks ? HostHint::AllowHalfRanks : HostHint::None),
          kind(kind) {}
    TypeProblem kind;
};

struct CryptomatteType {
    TypeMetadata metadata;
    RankLayout layout;
    Box data_window;     // union over the parts holding rank channels
    Box display_window;
    std::string compression;  // of the part holding rank 0, e.g. "zip"

    ManifestSource manifest_source = ManifestSource::None;
    std::filesystem::path sidecar_path;  // resolved, for ManifestSource::Sidecar
    // Never null; empty when there is none, or when it could not be read (then
    // manifest->unreadable_reason() says why, and `warnings` has code manifest-unreadable).
    std::shared_ptr<const Manifest> manifest;

    Warnings warnings;
    // Why this type cannot be decoded (unsupported hash, missing ranks, half ranks
    // without opt-in); empty when it can. Decoding such a type throws Error with it.
    std::string problem;
    TypeProblem problem_kind = TypeProblem::None;

    const std::string& name() const noexcept { return metadata.name; }
    std::size_t rank_count() const noexcept { return layout.ranks.size(); }
    bool usable() const noexcept { return problem.empty(); }
};

// A part of a truncated file: how many of its chunks are missing.
struct IncompletePart {
    int part = 0;
    int missing_chunks = 0;
    int chunks = 0;
};
// "part 0 is incomplete: 2 of 4 chunks are missing (a render that died?)", as info and lint say it.
std::string incomplete_part_message(const IncompletePart& part);

class CryptomatteFile;
namespace detail {
class CoreReadContext;
struct FileHeaders;
const std::shared_ptr<const CoreReadContext>& core_context(const CryptomatteFile& file) noexcept;
const FileHeaders& file_headers(const CryptomatteFile& file) noexcept;
}

class CryptomatteFile {
public:
    // Throws Error naming the file when it is missing, not a file, not an EXR, or has
    // no Cryptomatte metadata.
    static CryptomatteFile open(const std::filesystem::path& path, const OpenOptions& options = {});

    // The same from bytes in memory; `name` stands for the file in messages and anchors
    // sidecar manifests. Pixels are read from the bytes too.
    static CryptomatteFile open_memory(std::string bytes, const std::filesystem::path& name,
                                       const OpenOptions& options = {});

    const std::filesystem::path& path() const noexcept { return path_; }
    // The bytes of a file opened with open_memory(), else null.
    const std::shared_ptr<const std::string>& memory() const noexcept { return memory_; }
    const std::vector<CryptomatteType>& types() const noexcept { return types_; }
    int part_count() const noexcept { return part_count_; }
    const Warnings& warnings() const noexcept { return warnings_; }  // file-level
    // What wrote the file, as its header says: "Blender" (its BlenderMultiChannel attribute, or
    // a Software attribute that starts so), else the Software attribute, else "".
    const std::string& software() const noexcept { return software_; }
    // Parts whose chunk offset table lacks chunks (a render that died): found from the tables
    // and chunk headers, without decoding; reading their missing rows fails. Files opened from
    // memory are not checked.
    const std::vector<IncompletePart>& incomplete_parts() const noexcept { return incomplete_parts_; }

    // The type named `name` (its metadata key, its exact name, or the one name that matches
    // it as match_type_name does), or the only type when `name` is empty. Throws UnknownType
    // listing the available types (or "did you mean") otherwise, or UnusableType with the
    // type's problem if it is unusable.
    const CryptomatteType& type(std::string_view name) const;
    // The type whose name (or metadata key) is exactly `name`, or null: no loose matching and
    // no error, for hosts that compare the types of two files.
    const CryptomatteType* find_type(std::string_view name) const noexcept;

private:
    void read_headers(std::shared_ptr<const detail::FileHeaders> headers, const OpenOptions& options);

    std::filesystem::path path_;
    std::shared_ptr<const std::string> memory_;
    std::vector<CryptomatteType> types_;
    int part_count_ = 0;
    Warnings warnings_;
    std::string software_;
    std::vector<IncompletePart> incomplete_parts_;
    std::shared_ptr<const detail::CoreReadContext> core_;  // opened once, shared by its readers
    std::shared_ptr<const detail::FileHeaders> headers_;    // read once, when opened

    friend const std::shared_ptr<const detail::CoreReadContext>& detail::core_context(const CryptomatteFile&) noexcept;
    friend const detail::FileHeaders& detail::file_headers(const CryptomatteFile&) noexcept;
};

}  // namespace cryptomatte
