// The manifest of one Cryptomatte type: names and their IDs, indexed both ways.
#pragma once

#include <cryptomatte/error.h>
#include <cryptomatte/id.h>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace cryptomatte {

struct ManifestEntry {
    std::string name;
    Id id = 0;
};

// Names that share one ID: their mattes cannot be told apart.
struct Collision {
    Id id = 0;
    std::vector<std::string> names;
};

class Manifest {
public:
    Manifest() = default;

    // Parses a manifest JSON object {"name": "8 hex digits", ...}. The hex values get
    // the exponent fix, so raw-hash manifests (Blender, Cycles) match the pixels.
    // Known field breakages are repaired and reported in `warnings` (see
    // docs/manifest.md); anything else throws Error naming `file`, `type` and the
    // byte position, line and column of the problem. A large manifest (8 MB and more) is
    // parsed in pieces on up to `threads` threads (0: every core), reported as the
    // "manifest-pieces" accelerator (accelerators.h).
    static Manifest parse(std::string_view json, const std::string& file,
                          const std::string& type, Warnings* warnings = nullptr, int threads = 0);

    // The manifest of a type whose manifest could not be read (broken JSON, a missing
    // sidecar): empty, with the reason, so the type stays usable without names, as in the
    // gizmo, and selections by name can say why they match nothing.
    static Manifest unreadable(std::string reason);
    // Empty unless made by unreadable().
    const std::string& unreadable_reason() const noexcept { return unreadable_; }

    // Adds a name; a name seen before keeps its first ID.
    void add(std::string name, Id id);

    std::size_t size() const noexcept { return entries_.size(); }
    bool empty() const noexcept { return entries_.empty(); }

    // In the order they were added (file order for parsed manifests).
    const std::vector<ManifestEntry>& entries() const noexcept { return entries_; }

    std::optional<Id> find(std::string_view name) const;
    // Every name with this ID, in manifest order; empty when unknown.
    std::vector<std::string_view> names_for(Id id) const;
    bool contains(Id id) const;

    std::vector<Collision> collisions() const;

    // How many parsed hex values needed the exponent fix: non-zero means the writer stored
    // raw hashes (Blender, Cycles) instead of the float bits the spec asks for.
    std::size_t exponent_fixed_count() const noexcept { return exponent_fixed_; }

    // A compact JSON object with the names in manifest order.
    // Throws Error at `where` for a name that is not valid UTF-8 (JSON cannot hold it).
    std::string to_json(const Location& where = {}) const;

private:
    std::vector<ManifestEntry> entries_;
    std::size_t exponent_fixed_ = 0;
    std::string unreadable_;
    // Open-addressing tables of entry positions (see manifest.cpp): no allocation per
    // name, so a million-name manifest indexes in a fraction of the time of node maps.
    std::vector<std::uint64_t> by_name_;
    // First entry with the ID; the rare further names live in collided_.
    std::vector<std::uint64_t> by_id_;
    std::unordered_map<Id, std::vector<std::size_t>> collided_;
};

// Resolves a `manif_file` value against the EXR's folder. Refuses (throws Error) an
// empty or absolute path, one with `..` components, and one whose real location (after
// symlinks) lies outside the EXR's folder.
std::filesystem::path resolve_sidecar_path(const std::filesystem::path& exr_path,
                                           std::string_view manif_file,
                                           const std::string& type);

// Reads and parses a sidecar manifest (on up to `threads` threads, as Manifest::parse); errors
// name the sidecar file.
Manifest load_sidecar_manifest(const std::filesystem::path& sidecar, const std::string& type,
                               Warnings* warnings = nullptr, int threads = 0);

}  // namespace cryptomatte
