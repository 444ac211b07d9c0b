// A Cryptomatte render as renderers write them, made without our renderer or writer (OpenEXR
// directly), for benchmarks that do not flatter: names of real lengths (20 to 80 bytes,
// namespaced paths, some UTF-8), every name visible (or --visible of them), soft edges with several IDs in edge
// pixels, any rank count.
//
//   make_workload OUT.exr --names N --width W --height H [--ranks R] [--compression zip] [--visible V]
//
// The frame is a grid of cells, one per visible name (the few left over are background); each pixel's coverage is a soft
// Voronoi of the jittered cell centres near it (one ID inside a cell, two to four across
// its edges, a few pixels wide), sorted by coverage and cut to R ranks. --visible V shows V of
// the names, spread evenly over the manifest (a production manifest of 100,000 names of which a
// frame shows a few hundred); by default every name is visible.
#include <cryptomatte/id.h>

#include <ImfChannelList.h>
#include <ImfCompression.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <Imath/half.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace {

std::string real_name(int i) {
    std::string name;
    switch (i % 5) {
    case 0: name = fmt::format("/obj/instance1:instances:{}", i); break;
    case 1: name = fmt::format("asset{}:object_{:04d}", i % 13, i); break;
    case 2: name = fmt::format("/set/room_{}/chaise_{}/pied_arrière", i % 9, i); break;  // UTF-8
    case 3: name = fmt::format("build://project/SHOT_0420/GROUP_{}/mesh_{}", i % 11, i); break;
    default: name = fmt::format("/world/geo/props/crate_{}/crate_{}_lid", i, i); break;
    }
    // 20 to 80 bytes, spread by a hash of the index.
    const std::size_t target = 20 + (static_cast<std::size_t>(i) * 2654435761u >> 7) % 61;
    if (name.size() < target) name += "/" + std::string(target - name.size() - 1, 'x');
    return name;
}

}  // namespace

int main(int argc, char** argv) {
    std::string output;
    int names = 250, width = 1920, height = 1080, ranks = 6, visible = 0;
    std::string compression = "zip";
    CLI::App app{"Write a Cryptomatte EXR with names and edges as real renders have"};
    app.add_option("OUT", output)->required();
    app.add_option("--names", names)->check(CLI::Range(1, 1000000));
    app.add_option("--width", width)->check(CLI::Range(1, 16384));
    app.add_option("--height", height)->check(CLI::Range(1, 16384));
    app.add_option("--ranks", ranks)->check(CLI::Range(1, 64));
    app.add_option("--visible", visible, "names some pixel holds (default: all)")->check(CLI::Range(1, 1000000));
    app.add_option("--compression", compression)->check(CLI::IsMember({"none", "rle", "zips", "zip", "piz"}));
    bool beauty = false;
    app.add_flag("--beauty", beauty, "also a beauty, half-float R, G, B, A, as renderers write it");
    CLI11_PARSE(app, argc, argv);

    std::vector<cryptomatte::Id> ids;
    nlohmann::json manifest = nlohmann::json::object();
    for (int i = 0; i < names; ++i) {
        const std::string name = real_name(i);
        ids.push_back(cryptomatte::id_from_name(name));
        manifest[name] = cryptomatte::id_to_hex(ids.back());
    }

    // The names the cells show: every one, or `visible` of them spread over the manifest.
    if (visible == 0 || visible > names) visible = names;
    std::vector<cryptomatte::Id> shown(static_cast<std::size_t>(visible));
    for (int k = 0; k < visible; ++k)
        shown[static_cast<std::size_t>(k)] = ids[static_cast<std::size_t>(static_cast<long long>(k) * names / visible)];

    // Cells of about the same size, at least one per visible name.
    const double aspect = static_cast<double>(width) / height;
    const int columns = std::max(1, static_cast<int>(std::ceil(std::sqrt(visible * aspect))));
    const int rows = (visible + columns - 1) / columns;
    const double cell_w = static_cast<double>(width) / columns, cell_h = static_cast<double>(height) / rows;
    const auto centre = [&](int cx, int cy, double& x, double& y) {
        const std::uint32_t h = static_cast<std::uint32_t>(cx * 73856093) ^ static_cast<std::uint32_t>(cy * 19349663);
        x = (cx + 0.3 + 0.4 * ((h & 0xffff) / 65535.0)) * cell_w;
        y = (cy + 0.3 + 0.4 * ((h >> 16) / 65535.0)) * cell_h;
    };

    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    std::vector<float> planes(2 * static_cast<std::size_t>(ranks) * pixels, 0.0f);
    std::vector<std::pair<float, cryptomatte::Id>> samples;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const double px = x + 0.5, py = y + 0.5;
            const int cx = std::min(columns - 1, static_cast<int>(px / cell_w));
            const int cy = std::min(rows - 1, static_cast<int>(py / cell_h));
            double nearest = 1e300;
            double distance[9];
            int cell[9];
            int count = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int nx = cx + dx, ny = cy + dy;
                    if (nx < 0 || ny < 0 || nx >= columns || ny >= rows) continue;
                    double ox, oy;
                    centre(nx, ny, ox, oy);
                    distance[count] = (px - ox) * (px - ox) + (py - oy) * (py - oy);
                    cell[count] = ny * columns + nx;  // past the last name: the background
                    nearest = std::min(nearest, distance[count]);
                    ++count;
                }
            // Soft Voronoi: the weight falls with the extra distance to the nearest centre.
            samples.clear();
            double total = 0;
            for (int k = 0; k < count; ++k) {
                // Edges a few pixels wide.
                const double w = std::exp(-(std::sqrt(distance[k]) - std::sqrt(nearest)));
                if (w < 1e-3) continue;
                total += w;
                if (cell[k] >= visible) continue;  // the background's share is left uncovered
                samples.emplace_back(static_cast<float>(w), shown[static_cast<std::size_t>(cell[k])]);
            }
            // One ID may hold several cells: add them up, then rank by coverage.
            std::sort(samples.begin(), samples.end(), [](auto& a, auto& b) { return a.second < b.second; });
            std::vector<std::pair<float, cryptomatte::Id>> merged;
            for (const auto& s : samples) {
                if (!merged.empty() && merged.back().second == s.second) merged.back().first += s.first;
                else merged.push_back(s);
            }
            std::sort(merged.begin(), merged.end(), [](auto& a, auto& b) {
                return a.first != b.first ? a.first > b.first : a.second < b.second;
            });
            const std::size_t at = static_cast<std::size_t>(y) * width + x;
            for (std::size_t r = 0; r < merged.size() && r < static_cast<std::size_t>(ranks); ++r) {
                planes[(2 * r) * pixels + at] = cryptomatte::id_to_float(merged[r].second);
                planes[(2 * r + 1) * pixels + at] = static_cast<float>(merged[r].first / total);
            }
        }

    static const std::map<std::string, Imf::Compression> compressions = {
        {"none", Imf::NO_COMPRESSION}, {"rle", Imf::RLE_COMPRESSION}, {"zips", Imf::ZIPS_COMPRESSION},
        {"zip", Imf::ZIP_COMPRESSION}, {"piz", Imf::PIZ_COMPRESSION}};
    Imf::Header header(width, height);
    header.compression() = compressions.at(compression);
    const std::string key = "cryptomatte/0a1b2c3/";
    header.insert(key + "name", Imf::StringAttribute("CryptoObject"));
    header.insert(key + "hash", Imf::StringAttribute("MurmurHash3_32"));
    header.insert(key + "conversion", Imf::StringAttribute("uint32_to_float32"));
    header.insert(key + "manifest", Imf::StringAttribute(manifest.dump()));
    Imf::FrameBuffer frame_buffer;
    const char* suffixes[] = {"R", "G", "B", "A"};
    for (int r = 0; r < ranks; ++r)
        for (int half = 0; half < 2; ++half) {
            const int channel = 2 * r + half;
            const std::string name = fmt::format("CryptoObject{:02d}.{}", channel / 4, suffixes[channel % 4]);
            header.channels().insert(name, Imf::Channel(Imf::FLOAT));
            frame_buffer.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(planes.data() + channel * pixels),
                                                 sizeof(float), sizeof(float) * width));
        }
    // The beauty: each pixel the coverage-weighted colour of its IDs (their hashes' bytes), lit by
    // a gradient, so the display transform has every value to convert.
    std::vector<half> colour(beauty ? 4 * pixels : 0);
    if (beauty) {
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                const std::size_t at = static_cast<std::size_t>(y) * width + x;
                float rgb[3] = {0, 0, 0}, alpha = 0;
                for (int r = 0; r < ranks; ++r) {
                    const float c = planes[(2 * r + 1) * pixels + at];
                    const std::uint32_t id = cryptomatte::id_from_float(planes[(2 * r) * pixels + at]);
                    for (int k = 0; k < 3; ++k) rgb[k] += c * static_cast<float>((id >> (8 * k)) & 0xff) / 255.0f;
                    alpha += c;
                }
                const float light = 0.2f + 1.6f * static_cast<float>(x + y) / static_cast<float>(width + height);
                for (int k = 0; k < 3; ++k) colour[4 * at + k] = half(rgb[k] * light);
                colour[4 * at + 3] = half(alpha);
            }
        for (int k = 0; k < 4; ++k) {
            header.channels().insert(suffixes[k], Imf::Channel(Imf::HALF));
            frame_buffer.insert(suffixes[k], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(colour.data() + k),
                                                        4 * sizeof(half), 4 * sizeof(half) * width));
        }
    }
    Imf::OutputFile out(output.c_str(), header, 2);
    out.setFrameBuffer(frame_buffer);
    out.writePixels(height);
    fmt::print("{}: {} names ({} visible), {}x{}, {} ranks, {}\n", output, names, visible, width, height, ranks,
               compression);
    return 0;
}
