// The floor for extraction: OpenEXR's own multithreaded reader decoding only the rank
// channels of one type into float buffers, and nothing else. Every extraction figure in
// docs/performance.md is a ratio to this, measured in the same run. Multi-part files are read
// part by part: only the parts holding the type's ranks.
//
//   decode_floor FILE TYPE[,TYPE...] [--threads N] [--runs R]   prints the median seconds
//
// Several types, comma-separated, are decoded in one pass: the floor of a command that reads
// every type of a file (repack).
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputPart.h>
#include <ImfMultiPartInputFile.h>
#include <ImfThreading.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <regex>
#include <vector>

int main(int argc, char** argv) {
    std::string path;
    std::string type;
    int threads = 2;
    int runs = 5;
    CLI::App app{"Decode only the rank channels of one Cryptomatte type with OpenEXR"};
    app.add_option("FILE", path)->required();
    app.add_option("TYPE", type)->required();
    app.add_option("--threads", threads);
    app.add_option("--runs", runs);
    CLI11_PARSE(app, argc, argv);

    Imf::setGlobalThreadCount(threads);
    std::vector<double> seconds;
    std::size_t channels = 0;
    for (int run = 0; run < runs; ++run) {
        const auto start = std::chrono::steady_clock::now();
        Imf::MultiPartInputFile file(path.c_str(), threads);
        // Rank channels: <type>NN.<suffix>, never the preview.
        std::string alternatives;
        for (std::size_t from = 0; from <= type.size();) {
            const std::size_t comma = std::min(type.find(',', from), type.size());
            if (!alternatives.empty()) alternatives += '|';
            alternatives += std::regex_replace(type.substr(from, comma - from),
                                               std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)");
            from = comma + 1;
        }
        const std::regex rank("(" + alternatives + R"()\d\d\.[A-Za-z]+)");
        std::vector<std::vector<float>> planes;
        channels = 0;
        for (int p = 0; p < file.parts(); ++p) {
            Imf::InputPart part(file, p);
            const Imath::Box2i dw = part.header().dataWindow();
            const std::size_t width = static_cast<std::size_t>(dw.max.x - dw.min.x + 1);
            const std::size_t height = static_cast<std::size_t>(dw.max.y - dw.min.y + 1);
            Imf::FrameBuffer fb;
            for (auto c = part.header().channels().begin(); c != part.header().channels().end(); ++c) {
                if (!std::regex_match(c.name(), rank)) continue;
                planes.emplace_back(width * height);
                fb.insert(c.name(), Imf::Slice::Make(Imf::FLOAT, planes.back().data(), dw, sizeof(float),
                                                     width * sizeof(float)));
                ++channels;
            }
            if (fb.begin() == fb.end()) continue;
            part.setFrameBuffer(fb);
            part.readPixels(dw.min.y, dw.max.y);
        }
        seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(seconds.begin(), seconds.end());
    fmt::print("{:.4f}\n", seconds[seconds.size() / 2]);
    fmt::print(stderr, "decoded {} channels, {} runs, {} threads\n", channels, runs, threads);
    return channels == 0 ? 1 : 0;
}
