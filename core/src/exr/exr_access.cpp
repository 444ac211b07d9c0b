#include "exr/exr_access.h"

#include "exr/compression.h"

#include <cryptomatte/file.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputPart.h>
#include <Iex.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sys/stat.h>
#include <unistd.h>
#include <map>
#include <optional>

namespace cryptomatte::detail {

namespace {

void check_magic(const unsigned char* magic, std::size_t size, const std::string& name) {
    if (size < 4 || magic[0] != 0x76 || magic[1] != 0x2f || magic[2] != 0x31 || magic[3] != 0x01)
        throw Error(name, {}, "not an OpenEXR file", "not-exr");
}

// The bytes OpenEXR reads for an attribute of a fixed-size type, whatever its size field says;
// 0 for the types it reads `size` bytes of.
std::uint64_t fixed_size(const std::string& type) {
    static const std::pair<const char*, std::uint64_t> kSizes[] = {
        {"box2i", 16}, {"box2f", 16}, {"v2i", 8}, {"v2f", 8}, {"v2d", 16}, {"v3i", 12}, {"v3f", 12},
        {"v3d", 24}, {"int", 4}, {"float", 4}, {"double", 8}, {"compression", 1}, {"lineOrder", 1},
        {"envmap", 1}, {"deepImageState", 1}, {"tiledesc", 9}, {"chromaticities", 32},
        {"keycode", 28}, {"timecode", 8}, {"rational", 8}, {"m33f", 36}, {"m33d", 72},
        {"m44f", 64}, {"m44d", 128}};
    for (const auto& [name, bytes] : kSizes)
        if (type == name) return bytes;
    return 0;
}

// Little-endian reads through the callback, tracking the offset.
class HeaderCursor {
public:
    HeaderCursor(const std::function<std::size_t(std::uint64_t, std::size_t, char*)>& read,
                 std::uint64_t size, const std::string& name)
        : read_(read), size_(size), name_(name) {}

    void bytes(char* out, std::size_t n) {
        if (read_(at_, n, out) != n)
            throw Error(name_, {}, fmt::format("the file ends inside its header, at byte {}: it is "
                                               "truncated", std::min(at_ + n, size_)), "bad-header");
        at_ += n;
    }
    template <typename T>
    T value() {
        char raw[sizeof(T)];
        bytes(raw, sizeof raw);
        T v;
        std::memcpy(&v, raw, sizeof v);
        return v;
    }
    // An attribute or type name as OpenEXR reads it: up to a NUL, or 256 bytes without one
    // (the next byte then starts the next field).
    std::string text() {
        std::string out;
        for (char c = value<char>(); c != '\0'; c = value<char>()) {
            out += c;
            if (out.size() == 256) break;
        }
        return out;
    }
    void skip(std::uint64_t n) { at_ += n; }
    void back() { --at_; }
    std::uint64_t left() const noexcept { return at_ < size_ ? size_ - at_ : 0; }

private:
    const std::function<std::size_t(std::uint64_t, std::size_t, char*)>& read_;
    std::uint64_t size_;
    const std::string& name_;
    std::uint64_t at_ = 0;
};

struct PartSizes {
    std::optional<std::array<std::int32_t, 4>> data_window;
    std::optional<std::array<std::int32_t, 4>> display_window;
    std::optional<std::array<std::uint32_t, 2>> tile_size;
    std::optional<std::int32_t> chunk_count;
    int compression = -1;
    bool tiled = false;
};

// Refuses a window over kMaxPixels; returns its pixel count (0 when invalid: OpenEXR says so).
std::uint64_t window_pixels(const std::optional<std::array<std::int32_t, 4>>& box, const char* what,
                            const std::string& name) {
    if (!box) return 0;
    const std::int64_t w = std::int64_t((*box)[2]) - (*box)[0] + 1;
    const std::int64_t h = std::int64_t((*box)[3]) - (*box)[1] + 1;
    if (w <= 0 || h <= 0) return 0;
    if (w > kMaxPixels / h)  // w * h > kMaxPixels, without overflowing
        throw Error(name, {}, fmt::format("{} window {}x{} is too large (over {} pixels); refused", what,
                                          w, h, kMaxPixels), "bad-header");
    return static_cast<std::uint64_t>(w * h);
}

// Chunks in the part's offset table (level 0 only for tiles: a lower bound); 0 when unknown.
std::uint64_t chunk_count(const PartSizes& part) {
    if (part.chunk_count) return *part.chunk_count > 0 ? static_cast<std::uint64_t>(*part.chunk_count) : 0;
    if (!part.data_window) return 0;
    const auto& b = *part.data_window;
    const std::int64_t w = std::int64_t(b[2]) - b[0] + 1;
    const std::int64_t h = std::int64_t(b[3]) - b[1] + 1;
    if (w <= 0 || h <= 0) return 0;
    if (part.tiled) {
        if (!part.tile_size || (*part.tile_size)[0] == 0 || (*part.tile_size)[1] == 0) return 0;
        const std::uint64_t tx = (*part.tile_size)[0];
        const std::uint64_t ty = (*part.tile_size)[1];
        return ((std::uint64_t(w) + tx - 1) / tx) * ((std::uint64_t(h) + ty - 1) / ty);
    }
    const auto lines = static_cast<std::uint64_t>(lines_per_chunk_of_code(part.compression));
    return lines ? (std::uint64_t(h) + lines - 1) / lines : 0;
}

}  // namespace

HeaderCheck check_header_sizes(const std::function<std::size_t(std::uint64_t, std::size_t, char*)>& read,
                               std::uint64_t size, const std::string& name) {
    HeaderCursor in(read, size, name);
    in.skip(4);  // the magic number, already checked
    const auto version = in.value<std::int32_t>();
    const HeaderCheck openexr_decides{true, version};
    if ((version & 0xff) != 2) return openexr_decides;  // OpenEXR names the version it cannot read
    const bool multipart = (version & 0x1000) != 0;
    // OpenEXR refuses both flags at once; OpenEXRCore reads the file as multi-part.
    if (multipart && (version & 0x200) != 0) return openexr_decides;
    std::uint64_t chunks = 0;
    bool repeated = false;
    for (;;) {
        PartSizes part;
        part.tiled = !multipart && (version & 0x200) != 0;
        std::set<std::string> attributes;
        for (;;) {
            const std::string attribute = in.text();
            if (attribute.empty()) break;
            // OpenEXR keeps the last of two attributes of one name, OpenEXRCore the first.
            if (!attributes.insert(attribute).second) repeated = true;
            const std::string type = in.text();
            const auto bytes = in.value<std::int32_t>();
            const std::uint64_t fixed = fixed_size(type);
            if (bytes < 0) return openexr_decides;  // OpenEXR refuses the negative size itself
            if (!fixed && static_cast<std::uint64_t>(bytes) > in.left())
                throw Error(name, {}, fmt::format("header attribute \"{}\" claims {} bytes, but only {} "
                                                  "are left in the file: it is truncated or corrupt",
                                                  attribute, bytes, in.left()), "bad-header");
            const auto is = [&](const char* n, const char* t) { return attribute == n && type == t; };
            if (is("dataWindow", "box2i") || is("displayWindow", "box2i")) {
                std::array<std::int32_t, 4> box{};
                for (auto& v : box) v = in.value<std::int32_t>();
                (attribute == "dataWindow" ? part.data_window : part.display_window) = box;
            } else if (is("tiles", "tiledesc")) {
                part.tile_size = std::array<std::uint32_t, 2>{in.value<std::uint32_t>(), in.value<std::uint32_t>()};
                in.skip(1);
            } else if (is("compression", "compression")) {
                part.compression = static_cast<unsigned char>(in.value<char>());
            } else if (is("chunkCount", "int")) {
                part.chunk_count = in.value<std::int32_t>();
            } else if (is("type", "string") && bytes < 64) {
                std::string value(static_cast<std::size_t>(bytes), '\0');
                in.bytes(value.data(), value.size());
                part.tiled = value == "tiledimage" || value == "deeptile";
            } else if (type == "preview") {
                // OpenEXR allocates width x height RGBA pixels, then reads them, whatever the size.
                const std::uint64_t w = in.value<std::uint32_t>();
                const std::uint64_t h = in.value<std::uint32_t>();
                if (w != 0 && h > in.left() / 4 / w)  // w * h * 4 > left, without overflowing
                    throw Error(name, {}, fmt::format("header attribute \"{}\" claims a {}x{} preview, but "
                                                      "only {} bytes are left in the file: it is corrupt",
                                                      attribute, w, h, in.left()), "bad-header");
                in.skip(w * h * 4);
            } else if (type == "stringvector") {
                // Each string's length is allocated before it is read.
                for (std::int64_t left = bytes; left > 0;) {
                    const auto length = left >= 4 ? in.value<std::int32_t>() : -1;
                    left -= 4;
                    if (length < 0 || length > left)
                        throw Error(name, {}, fmt::format("header attribute \"{}\" holds a string "
                                                          "longer than the attribute: it is corrupt",
                                                          attribute), "bad-header");
                    in.skip(static_cast<std::uint64_t>(length));
                    left -= length;
                }
            } else if (type == "chlist") {
                // Read up to the empty name, whatever the size says: name, then 16 bytes.
                while (!in.text().empty()) in.skip(16);
            } else {
                // Fixed-size types are read whole even when their size field says otherwise.
                in.skip(fixed ? fixed : static_cast<std::uint64_t>(bytes));
            }
        }
        const std::uint64_t data_pixels = window_pixels(part.data_window, "data", name);
        window_pixels(part.display_window, "display", name);
        if (part.tile_size) {
            // OpenEXR allocates a whole tile's buffer for every channel, however small the image.
            const std::uint64_t tile = std::uint64_t((*part.tile_size)[0]) * (*part.tile_size)[1];
            if (tile > std::max<std::uint64_t>(data_pixels, kMaxTilePixels))
                throw Error(name, {}, fmt::format("tiles of {}x{} pixels are larger than the image and than {} "
                                                  "pixels; refused", (*part.tile_size)[0], (*part.tile_size)[1],
                                                  kMaxTilePixels), "bad-header");
        }
        chunks += chunk_count(part);
        if (!multipart) break;
        if (in.value<char>() == '\0') break;  // the empty header after the last part
        in.back();
    }
    if (chunks > in.left() / 8)
        throw Error(name, {}, fmt::format("the offset table{} of {} chunk{} need{} {} bytes, but only {} "
                                          "are left after the header: the file is truncated or corrupt",
                                          multipart ? "s" : "", chunks, chunks == 1 ? "" : "s",
                                          multipart ? "" : "s", chunks * 8, in.left()), "bad-header");
    return HeaderCheck{repeated, version};
}

MemoryStream::MemoryStream(std::shared_ptr<const std::string> bytes, const std::string& name)
    : Imf::IStream(name.c_str()), bytes_(std::move(bytes)) {}

bool MemoryStream::read(char c[], int n) {
    if (n < 0 || position_ > bytes_->size() || static_cast<uint64_t>(n) > bytes_->size() - position_)
        throw std::runtime_error("unexpected end of file");
    std::memcpy(c, bytes_->data() + position_, static_cast<std::size_t>(n));
    position_ += static_cast<uint64_t>(n);
    return position_ < bytes_->size();
}

namespace {
constexpr std::size_t kStreamBuffer = std::size_t(1) << 20;
}

BufferedFileStream::BufferedFileStream(const std::filesystem::path& path) : Imf::IStream(path.c_str()) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    struct stat st {};
    if (fd_ < 0 || ::fstat(fd_, &st) != 0) {
        const int error = errno;
        if (fd_ >= 0) ::close(fd_);
        throw Error(path.string(), {}, fmt::format("cannot open: {}", std::strerror(error)), "unreadable");
    }
    size_ = static_cast<uint64_t>(st.st_size);
    buffer_.resize(kStreamBuffer);
}

BufferedFileStream::~BufferedFileStream() { ::close(fd_); }

void BufferedFileStream::fill() {
    buffer_start_ = position_;
    buffered_ = 0;
    while (buffered_ < buffer_.size()) {
        const ssize_t got = ::pread(fd_, buffer_.data() + buffered_, buffer_.size() - buffered_,
                                    static_cast<off_t>(buffer_start_ + buffered_));
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) Iex::throwErrnoExc();
        if (got == 0) break;
        buffered_ += static_cast<std::size_t>(got);
    }
}

bool BufferedFileStream::read(char c[], int n) {
    // A string attribute comes a byte a call: no library call for those.
    if (n == 1 && position_ >= buffer_start_ && position_ < buffer_start_ + buffered_) {
        *c = buffer_[static_cast<std::size_t>(position_++ - buffer_start_)];
        return position_ < size_;
    }
    if (n < 0 || position_ > size_ || static_cast<uint64_t>(n) > size_ - position_)
        throw Iex::InputExc("unexpected end of file");
    auto wanted = static_cast<std::size_t>(n);
    while (wanted > 0) {
        if (position_ < buffer_start_ || position_ >= buffer_start_ + buffered_) {
            if (wanted >= buffer_.size()) {
                // A chunk larger than the buffer goes straight to its destination.
                const ssize_t got = ::pread(fd_, c, wanted, static_cast<off_t>(position_));
                if (got < 0 && errno == EINTR) continue;
                if (got < 0) Iex::throwErrnoExc();
                if (got == 0) throw Iex::InputExc("unexpected end of file");
                c += got;
                position_ += static_cast<uint64_t>(got);
                wanted -= static_cast<std::size_t>(got);
                continue;
            }
            fill();
            if (buffered_ == 0) throw Iex::InputExc("unexpected end of file");
        }
        const std::size_t offset = static_cast<std::size_t>(position_ - buffer_start_);
        const std::size_t take = std::min(wanted, buffered_ - offset);
        std::memcpy(c, buffer_.data() + offset, take);
        c += take;
        position_ += take;
        wanted -= take;
    }
    return position_ < size_;
}

HeaderCheck check_exr_file(const std::filesystem::path& path) {
    const std::string name = path.string();
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status)) throw Error(name, {}, "no such file", "not-found");
    if (std::filesystem::is_directory(status)) throw Error(name, {}, "is a directory, not an EXR file", "not-a-file");
    if (!std::filesystem::is_regular_file(status)) throw Error(name, {}, "is not a regular file", "not-a-file");

    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(name, {}, fmt::format("cannot open: {}", std::strerror(errno)), "unreadable");
    unsigned char magic[4] = {};
    in.read(reinterpret_cast<char*>(magic), 4);
    check_magic(magic, static_cast<std::size_t>(in.gcount()), name);
    return check_header_sizes([&in](std::uint64_t at, std::size_t n, char* out) -> std::size_t {
        in.clear();
        in.seekg(static_cast<std::streamoff>(at));
        in.read(out, static_cast<std::streamsize>(n));
        return static_cast<std::size_t>(in.gcount());
    }, std::filesystem::file_size(path, ec), name);
}

ExrInput open_exr(const std::filesystem::path& path) {
    const std::string name = path.string();
    check_exr_file(path);
    ExrInput input;
    input.stream_ = std::make_unique<BufferedFileStream>(path);
    try {
        input.file_ = std::make_unique<Imf::MultiPartInputFile>(*input.stream_, Imf::globalThreadCount());
    } catch (const std::exception& e) {
        throw Error(name, {}, fmt::format("cannot read EXR header: {}", e.what()), "bad-header");
    }
    return input;
}

HeaderCheck check_exr_bytes(const std::string& data, const std::string& name) {
    check_magic(reinterpret_cast<const unsigned char*>(data.data()), data.size(), name);
    return check_header_sizes([&data](std::uint64_t at, std::size_t n, char* out) -> std::size_t {
        if (at >= data.size()) return 0;
        const std::size_t copied = std::min<std::uint64_t>(n, data.size() - at);
        std::memcpy(out, data.data() + at, copied);
        return copied;
    }, data.size(), name);
}

ExrInput open_exr_memory(std::shared_ptr<const std::string> bytes, const std::string& name) {
    check_exr_bytes(*bytes, name);
    ExrInput input;
    input.stream_ = std::make_unique<MemoryStream>(std::move(bytes), name);
    try {
        input.file_ = std::make_unique<Imf::MultiPartInputFile>(*input.stream_, Imf::globalThreadCount());
    } catch (const std::exception& e) {
        throw Error(name, {}, fmt::format("cannot read EXR header: {}", e.what()), "bad-header");
    }
    return input;
}

ExrInput open_exr(const CryptomatteFile& file) {
    return file.memory() ? open_exr_memory(file.memory(), file.path().string()) : open_exr(file.path());
}

void refuse_huge_union(const Box& window, const std::string& file) {
    if (window.empty()) return;
    const std::int64_t w = std::int64_t(window.xmax) - window.xmin + 1;
    const std::int64_t h = std::int64_t(window.ymax) - window.ymin + 1;
    if (w > kMaxPixels / h)
        throw Error(file, {}, fmt::format("the parts' data windows span {}x{} pixels together, over {}; refused", w, h,
                                          kMaxPixels),
                    "bad-header");
}

std::string claim_channel_name(std::set<std::string>& seen, const std::optional<std::string>& part_name,
                               const std::string& channel) {
    std::string name = channel;
    if (seen.count(name) && part_name) name = *part_name + "." + name;
    return seen.insert(name).second ? name : std::string();
}

Imf::Header exr_header(const Box& display, const Box& window, Imf::Compression compression) {
    Imf::Header header(Imath::Box2i({display.xmin, display.ymin}, {display.xmax, display.ymax}),
                       Imath::Box2i({window.xmin, window.ymin}, {window.xmax, window.ymax}));
    header.compression() = compression;
    return header;
}

void read_channel_rows(Imf::MultiPartInputFile& exr, const std::vector<ChannelRef>& channels,
                       const Box& window, int y0, int y1, const std::vector<float*>& planes,
                       const std::string& file, const std::string& type) {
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
            throw Error(file, type, fmt::format("cannot read pixels in rows {}..{}: {}", y0, y1, e.what()), "bad-pixels");
        }
    }
}

}  // namespace cryptomatte::detail
