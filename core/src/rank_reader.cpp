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

namespace {

void check_magic(const unsigned char* magic, std::size_t size, const std::string& name) {
    if (size < 4 || magic[0] != 0x76 || magic[1] != 0x2f || magic[2] != 0x31 || magic[3] != 0x01)
        throw Error(name, {}, "not an OpenEXR file");
}

}  // namespace

MemoryStream::MemoryStream(std::shared_ptr<const std::string> bytes, const std::string& name)
    : Imf::IStream(name.c_str()), bytes_(std::move(bytes)) {}

bool MemoryStream::read(char c[], int n) {
    if (n < 0 || position_ > bytes_->size() || static_cast<uint64_t>(n) > bytes_->size() - position_)
        throw std::runtime_error("unexpected end of file");
    std::memcpy(c, bytes_->data() + position_, static_cast<std::size_t>(n));
    position_ += static_cast<uint64_t>(n);
    return position_ < bytes_->size();
}

char* MemoryStream::readMemoryMapped(int n) {
    if (n < 0 || position_ > bytes_->size() || static_cast<uint64_t>(n) > bytes_->size() - position_)
        throw std::runtime_error("unexpected end of file");
    // OpenEXR's interface is not const-correct; it only reads through this pointer.
    char* at = const_cast<char*>(bytes_->data()) + position_;
    position_ += static_cast<uint64_t>(n);
    return at;
}

ExrInput open_exr(const std::filesystem::path& path) {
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
    check_magic(magic, static_cast<std::size_t>(in.gcount()), name);

    ExrInput input;
    try {
        input.file_ = std::make_unique<Imf::MultiPartInputFile>(name.c_str(), Imf::globalThreadCount());
    } catch (const std::exception& e) {
        throw Error(name, {}, fmt::format("cannot read EXR header: {}", e.what()));
    }
    return input;
}

ExrInput open_exr_memory(std::shared_ptr<const std::string> bytes, const std::string& name) {
    check_magic(reinterpret_cast<const unsigned char*>(bytes->data()), bytes->size(), name);
    ExrInput input;
    input.stream_ = std::make_unique<MemoryStream>(std::move(bytes), name);
    try {
        input.file_ = std::make_unique<Imf::MultiPartInputFile>(*input.stream_, Imf::globalThreadCount());
    } catch (const std::exception& e) {
        throw Error(name, {}, fmt::format("cannot read EXR header: {}", e.what()));
    }
    return input;
}

ExrInput open_exr(const CryptomatteFile& file) {
    return file.memory() ? open_exr_memory(file.memory(), file.path().string()) : open_exr(file.path());
}

int resolve_thread_count(int requested) noexcept {
    if (requested > 0) return requested;
    return std::max(1u, std::thread::hardware_concurrency());
}

void use_exr_threads(int threads) {
    if (Imf::globalThreadCount() != threads) Imf::setGlobalThreadCount(threads);
}

RankReader::RankReader(const CryptomatteFile& file, const CryptomatteType& type)
    : file_(file), type_(type), exr_(open_exr(file)), window_(type.data_window),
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
