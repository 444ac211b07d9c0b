// Where an extraction's time goes, in one process and one run: decoding plus summing, with
// core's chunk decoder and with OpenEXR's reader, for one matte and for every name; and the
// time to write the outputs alone, which the targets of docs/performance.md leave out: for
// every name, the decode into each name's box and the channels layout written from the boxes.
// Prints one "measure median-seconds" line each.
//
//   extract_phases FILE TYPE NAME [--threads N] [--runs R] [--out DIR] [--no-writing]
#include <cryptomatte/file.h>
#include <cryptomatte/image_io.h>
#include <cryptomatte/matte.h>
#include <cryptomatte/matte_list.h>
#include <cryptomatte/parallel.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "median_seconds.h"
#include "output/exr_layouts.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>

int main(int argc, char** argv) {
    using namespace cryptomatte;
    std::string path, type_name, name, out = ".";
    int threads = 2, runs = 3;
    CLI::App app{"Time the phases of an extraction"};
    app.add_option("FILE", path)->required();
    app.add_option("TYPE", type_name)->required();
    app.add_option("NAME", name)->required();
    app.add_option("--threads", threads);
    app.add_option("--runs", runs);
    app.add_option("--out", out, "Folder for the written outputs");
    bool no_writing = false;
    app.add_flag("--no-writing", no_writing, "Only the decode + sum passes");
    CLI11_PARSE(app, argc, argv);
    init_openexr_threads(threads);

    try {
        const CryptomatteFile file = CryptomatteFile::open(path);
        const CryptomatteType& type = file.type(type_name);
        const IdSet one = MatteList::parse(name).resolve(type.manifest.get());
        std::vector<IdSet> all;
        std::vector<std::string> names;
        for (const ManifestEntry& entry : type.manifest->entries()) {
            all.push_back(IdSet{entry.id});
            names.push_back(fmt::format("m{}", names.size()));
        }
        const MatteOptions options;
        const auto discard = [](const FloatImage&) {};

        for (const char* decoder : {"core", "openexr"}) {
            if (decoder == std::string("openexr")) setenv("CRYPTOMATTE_DECODER", "openexr", 1);
            else unsetenv("CRYPTOMATTE_DECODER");
            fmt::print("compute_one_{} {:.4f}\n", decoder, median_seconds(runs, [&] {
                stream_mattes(file, type, {one}, options, {}, discard, std::nullopt, threads);
            }));
            fmt::print("compute_all_{} {:.4f}\n", decoder, median_seconds(runs, [&] {
                stream_mattes(file, type, all, options, names, discard, std::nullopt, threads);
            }));
        }
        unsetenv("CRYPTOMATTE_DECODER");

        if (no_writing) {
            fmt::print("names {}\n", all.size());
            return 0;
        }
        // Writing one matte alone: the same pass writing as extract does, less the pass discarding.
        const double one_pass = median_seconds(runs, [&] { stream_mattes(file, type, {one}, options, {}, discard, std::nullopt, threads); });
        const std::filesystem::path target = std::filesystem::path(out) / "extract_phases.exr";
        WriteOptions zip;
        const double one_written = median_seconds(runs, [&] {
            ExrStreamWriter writer(target, type.display_window, type.display_window, {"A"}, {}, zip, threads);
            stream_mattes(file, type, {one}, options, {"A"}, [&](const FloatImage& b) { writer.write(b); },
                          std::nullopt, threads);
            writer.commit();
        });
        fmt::print("write_one_zip {:.4f}\n", std::max(0.0, one_written - one_pass));
        // Every name as extract --all computes it, each over its box (two passes), then the
        // channels layout written from the boxes alone, as extract --all writes it.
        std::vector<FloatImage> boxes;
        fmt::print("compute_all_boxes {:.4f}\n", median_seconds(runs, [&] {
            boxes = compute_cropped_mattes(file, type, all, options, names, std::nullopt, threads);
        }));
        for (const char* compression : {"zip", "rle"}) {
            WriteOptions write;
            write.compression = compression;
            fmt::print("write_all_{} {:.4f}\n", compression, median_seconds(runs, [&] {
                write_exr_channels(target, type.display_window, type.display_window, boxes, names, {}, write, threads);
            }));
        }
        std::filesystem::remove(target);
        fmt::print("names {}\n", all.size());
    } catch (const Error& e) {
        fmt::print(stderr, "extract_phases: {}\n", e.what());
        return 1;
    }
    return 0;
}
