#include "synthetic_exr.h"

#include <fstream>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>
#include <ImfTiledOutputPart.h>
#include <ImfTileDescriptionAttribute.h>

#include <fmt/format.h>
#include <half.h>

#include <atomic>
#include <map>
#include <random>
#include <unistd.h>

namespace cryptomatte::test {

namespace fs = std::filesystem;

SyntheticExr& SyntheticExr::with_metadata(const std::string& manifest_json, const std::string& key,
                                          const std::string& prefix) {
    const std::string base = prefix + key + "/";
    attributes.emplace_back(base + "name", type_name);
    attributes.emplace_back(base + "hash", "MurmurHash3_32");
    attributes.emplace_back(base + "conversion", "uint32_to_float32");
    if (!manifest_json.empty()) attributes.emplace_back(base + "manifest", manifest_json);
    return *this;
}

void add_undecodable_type(SyntheticExr& spec) {
    spec.attributes.emplace_back("cryptomatte/def5678/name", "CryptoMaterial");
    spec.attributes.emplace_back("cryptomatte/def5678/hash", "md5");
    spec.attributes.emplace_back("cryptomatte/def5678/conversion", "uint32_to_float32");
    spec.attributes.emplace_back("cryptomatte/def5678/manifest", "{}");
    for (const char* c : {"CryptoMaterial00.R", "CryptoMaterial00.G", "CryptoMaterial00.B", "CryptoMaterial00.A"})
        spec.extra_channels.emplace_back(c);
    spec.extra_value = 0.25f;
}

namespace {

struct Plane {
    std::string channel;
    Imf::PixelType type;
    std::vector<float> floats;
    std::vector<half> halves;
};

}  // namespace

void write_exr(const fs::path& path, const SyntheticExr& spec) {
    const Box& d = spec.data;
    const int w = d.width();
    const int h = d.height();
    const int layer_count = (spec.rank_count + 1) / 2;

    // part index -> planes
    std::map<int, std::vector<Plane>> parts;
    auto part_of = [&](int layer) { return spec.part_per_layer ? layer : 0; };
    auto part_name = [&](int part) {
        return spec.part_per_layer ? fmt::format("{}{:02d}", spec.type_name, part) : std::string("rgba");
    };
    auto add_plane = [&](int part, std::string channel, Imf::PixelType type) -> Plane& {
        auto& list = parts[part];
        list.push_back(Plane{std::move(channel), type, {}, {}});
        list.back().floats.assign(static_cast<std::size_t>(w) * h, 0.0f);
        return list.back();
    };

    if (spec.write_preview)
        for (int c = 0; c < 3; ++c) add_plane(0, spec.type_name + "." + spec.suffixes[c], Imf::HALF);
    for (const std::string& channel : spec.extra_channels)
        add_plane(0, channel, Imf::FLOAT).floats.assign(static_cast<std::size_t>(w) * h, spec.extra_value);

    std::map<int, std::vector<Plane*>> rank_planes;  // rank -> {id, coverage}
    std::vector<std::pair<int, std::size_t>> rank_slots;  // (part, plane index) in fill order
    for (int layer = 0; layer < layer_count; ++layer) {
        bool skipped = false;
        for (int s : spec.skip_layers) skipped |= s == layer;
        if (skipped) continue;
        for (int c = 0; c < 4; ++c) {
            if (2 * layer + c / 2 >= spec.rank_count) break;
            const std::string prefix =
                spec.prefix_with_part_name ? part_name(part_of(layer)) + "." : std::string();
            const std::string channel = prefix + fmt::format("{}{:02d}.{}", spec.type_name,
                                                                       layer, spec.suffixes[c]);
            add_plane(part_of(layer), channel, spec.rank_type);
            rank_slots.emplace_back(part_of(layer), parts[part_of(layer)].size() - 1);
        }
    }
    // Take pointers only once every plane exists, so no vector moves under them.
    std::size_t slot = 0;
    for (int layer = 0; layer < layer_count; ++layer) {
        bool skipped = false;
        for (int s : spec.skip_layers) skipped |= s == layer;
        if (skipped) continue;
        for (int c = 0; c < 4; ++c) {
            const int rank = 2 * layer + c / 2;
            if (rank >= spec.rank_count) break;
            auto [part, index] = rank_slots[slot++];
            rank_planes[rank].push_back(&parts[part][index]);
        }
    }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const RankList ranks = spec.pixel(d.xmin + x, d.ymin + y);
            for (std::size_t r = 0; r < ranks.size() && r < static_cast<std::size_t>(spec.rank_count); ++r) {
                auto it = rank_planes.find(static_cast<int>(r));
                if (it == rank_planes.end()) continue;
                const std::size_t i = static_cast<std::size_t>(y) * w + x;
                it->second[0]->floats[i] = id_to_float(ranks[r].first);
                it->second[1]->floats[i] = ranks[r].second;
            }
        }

    std::vector<Imf::Header> headers;
    for (auto& [part, planes] : parts) {
        Imf::Header header(Imath::Box2i({spec.display.xmin, spec.display.ymin},
                                        {spec.display.xmax, spec.display.ymax}),
                           Imath::Box2i({d.xmin, d.ymin}, {d.xmax, d.ymax}));
        header.compression() = static_cast<std::size_t>(part) < spec.part_compressions.size()
                                   ? spec.part_compressions[static_cast<std::size_t>(part)]
                                   : spec.compression;
        header.setName(part_name(part));
        header.setType(spec.tiled ? Imf::TILEDIMAGE : Imf::SCANLINEIMAGE);
        if (spec.tiled) header.setTileDescription(Imf::TileDescription(4, 4, Imf::ONE_LEVEL));
        for (const auto& [key, value] : spec.attributes) header.insert(key, Imf::StringAttribute(value));
        for (Plane& plane : planes) {
            header.channels().insert(plane.channel, Imf::Channel(plane.type));
            if (plane.type == Imf::HALF)
                plane.halves.assign(plane.floats.begin(), plane.floats.end());
        }
        headers.push_back(header);
    }

    Imf::MultiPartOutputFile out(path.c_str(), headers.data(), static_cast<int>(headers.size()));
    int index = 0;
    for (auto& [part, planes] : parts) {
        Imf::FrameBuffer fb;
        for (Plane& plane : planes) {
            const bool is_half = plane.type == Imf::HALF;
            const std::size_t size = is_half ? sizeof(half) : sizeof(float);
            const void* base = is_half ? static_cast<const void*>(plane.halves.data())
                                       : static_cast<const void*>(plane.floats.data());
            fb.insert(plane.channel, Imf::Slice::Make(plane.type, base, Imath::V2i(d.xmin, d.ymin), w, h,
                                                      size, size * w));
        }
        if (spec.tiled) {
            Imf::TiledOutputPart tiled(out, index);
            tiled.setFrameBuffer(fb);
            tiled.writeTiles(0, tiled.numXTiles() - 1, 0, tiled.numYTiles() - 1);
        } else {
            Imf::OutputPart scan(out, index);
            scan.setFrameBuffer(fb);
            scan.writePixels(h);
        }
        ++index;
    }
}

TempDir::TempDir() {
    static std::atomic<unsigned> counter{0};
    std::random_device random;
    path_ = fs::temp_directory_path() /
            fmt::format("cryptomatte-test-{}-{}-{}", ::getpid(), counter++, random());
    fs::create_directories(path_);
}

fs::path TempDir::write(const fs::path& relative, std::string_view text) const {
    const fs::path file = path_ / relative;
    fs::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << text;
    return file;
}

TempDir::~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
}

}  // namespace cryptomatte::test
