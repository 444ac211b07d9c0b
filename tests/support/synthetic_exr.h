// Test support: writes small Cryptomatte EXRs with exactly known ranks, in the layouts
// real renderers use (suffix spellings, parts, tiles, windows, half ranks), so decoder
// rules can be tested without the renderer.
#pragma once

#include <cryptomatte/id.h>
#include <cryptomatte/image.h>

#include <ImfCompression.h>
#include <ImfPixelType.h>

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace cryptomatte::test {

using RankList = std::vector<std::pair<Id, float>>;  // (id, coverage), rank order

struct SyntheticExr {
    std::string type_name = "CryptoObject";
    int rank_count = 6;
    std::string suffixes[4] = {"R", "G", "B", "A"};  // or r/g/b/a, red/green/blue/alpha
    Box display{0, 0, 7, 5};
    Box data{0, 0, 7, 5};
    bool tiled = false;
    // Each rank layer in its own part, named after the layer (as Nuke's split writes).
    bool part_per_layer = false;
    bool prefix_with_part_name = false;  // channels named "<part>.<channel>"
    Imf::PixelType rank_type = Imf::FLOAT;
    Imf::Compression compression = Imf::ZIP_COMPRESSION;
    std::vector<Imf::Compression> part_compressions;  // per part, overriding `compression`
    // Float channels in part 0, each filled with `extra_value` (another type's look-alikes, AOVs).
    std::vector<std::string> extra_channels;
    float extra_value = 0.25f;
    bool write_preview = true;
    std::vector<int> skip_layers;  // rank layer numbers to leave out
    // String attributes, e.g. {"cryptomatte/abc1234/name", "CryptoObject"}.
    std::vector<std::pair<std::string, std::string>> attributes;
    std::function<RankList(int x, int y)> pixel = [](int, int) { return RankList{}; };

    // The standard metadata for `type_name` with this manifest JSON.
    SyntheticExr& with_metadata(const std::string& manifest_json, const std::string& key = "abc1234",
                                const std::string& prefix = "cryptomatte/");
};

void write_exr(const std::filesystem::path& path, const SyntheticExr& spec);

// Metadata (key def5678) and one rank layer of float channels, each 0.25, for a second type,
// CryptoMaterial, whose hash "md5" no decoder defines: a type that cannot be decoded.
void add_undecodable_type(SyntheticExr& spec);

// A fresh empty folder under the system temp folder, removed by the destructor.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const noexcept { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
    // Writes `text` to `relative` inside (making its folders); returns the file's path.
    std::filesystem::path write(const std::filesystem::path& relative, std::string_view text) const;

private:
    std::filesystem::path path_;
};

}  // namespace cryptomatte::test
