#include "rank_reader.h"

#include "exr_access.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputPart.h>
#include <ImfThreading.h>
#include <Iex.h>

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <thread>

namespace cryptomatte::detail {

std::unique_ptr<Imf::MultiPartInputFile> open_exr(const std::filesystem::path& path) {
    const std::string name = path.string();
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status)) throw Error(name, {}, "no such file");
    if (std::filesystem::is_directory(status)) throw Error(name, {}, "is a directory, not an EXR file");
    if (!std::filesystem::is_regular_file(status)) throw Error(name, {}, "is not a regular file");

    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(name, {}, fmt::format("cannot open: {}", std::strerror(errno)));
    unsigned char magic[4] = {};
    in.read(reinterpret_cast<char*>(magic), 4);
    if (in.gcount() != 4 || magic[0] != 0x76 || magic[1] != 0x2f || magic[2] != 0x31 ||
        magic[3] != 0x01)
        throw Error(name, {}, "not an OpenEXR file");

    try {
        return std::make_unique<Imf::MultiPartInputFile>(name.c_str(),
                                                         Imf::globalThreadCount());
    } catch (const std::exception& e) {
        throw Error(name, {}, fmt::format("cannot read EXR header: {}", e.what()));
    }
}

int resolve_thread_count(int requested) noexcept {
    if (requested > 0) return requested;
    return std::max(1u, std::thread::hardware_concurrency());
}

void use_exr_threads(int threads) {
    if (Imf::globalThreadCount() != threads) Imf::setGlobalThreadCount(threads);
}

RankReader::RankReader(const CryptomatteFile& file, const CryptomatteType& type)
    : file_(file), type_(type), exr_(open_exr(file.path())), window_(type.data_window),
      ranks_(type.rank_count()) {
    // Lines per chunk: 16 for ZIP, 32 for PIZ/B44, 256 for DWAB; 64 keeps most whole.
    const auto& header = exr_->header(type.layout.ranks.at(0).id.part);
    if (header.compression() == Imf::DWAB_COMPRESSION) block_rows_ = 256;
}

RankReader::~RankReader() = default;

void read_channel_rows(Imf::MultiPartInputFile& exr, const std::vector<ChannelRef>& channels,
                       const Box& window, int y0, int y1, const std::vector<float*>& planes,
                       const std::string& file, const std::string& layer) {
    const std::size_t row_floats = static_cast<std::size_t>(window.width());
    const auto rows = static_cast<int64_t>(y1 - y0 + 1);
    // One frame buffer per part.
    std::map<int, Imf::FrameBuffer> frame_buffers;
    for (std::size_t c = 0; c < channels.size(); ++c)
        frame_buffers[channels[c].part].insert(
            channels[c].name,
            Imf::Slice::Make(Imf::FLOAT, planes[c], Imath::V2i(window.xmin, y0), window.width(),
                             rows, sizeof(float), row_floats * sizeof(float)));

    for (auto& [part_index, frame_buffer] : frame_buffers) {
        try {
            Imf::InputPart part(exr, part_index);
            const Imath::Box2i dw = part.header().dataWindow();
            const int from = std::max(y0, dw.min.y);
            const int to = std::min(y1, dw.max.y);
            if (from > to) continue;
            part.setFrameBuffer(frame_buffer);
            part.readPixels(from, to);
        } catch (const std::exception& e) {
            throw Error(file, layer, fmt::format("cannot read pixels in rows {}..{}: {}", y0, y1, e.what()));
        }
    }
}

void RankReader::read(int y0, int y1) {
    y0_ = y0;
    rows_ = static_cast<std::size_t>(y1 - y0 + 1);
    const std::size_t plane_floats = rows_ * static_cast<std::size_t>(width());
    buffer_.assign(2 * ranks_ * plane_floats, 0.0f);
    std::vector<ChannelRef> channels;
    std::vector<float*> planes;
    for (std::size_t r = 0; r < ranks_; ++r) {
        channels.push_back(type_.layout.ranks[r].id);
        channels.push_back(type_.layout.ranks[r].coverage);
        planes.push_back(buffer_.data() + 2 * r * plane_floats);
        planes.push_back(buffer_.data() + (2 * r + 1) * plane_floats);
    }
    read_channel_rows(*exr_, channels, window_, y0, y1, planes, file_.path().string(), type_.name());
}

}  // namespace cryptomatte::detail
