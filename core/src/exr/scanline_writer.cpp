#include "exr/scanline_writer.h"

#include <cryptomatte/error.h>
#include <cryptomatte/parallel.h>

#include "exr/chunk_compress.h"
#include "exr/compression.h"
#include "exr/core_context.h"
#include "exr/exr_access.h"
#include "exr/zip_seam.h"

#include <ImfChannelList.h>
#include <ImfIO.h>
#include <ImfVersion.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <system_error>

namespace cryptomatte::detail {

static_assert(std::endian::native == std::endian::little, "EXR files are little-endian; so is this machine's memory");

namespace {

// OpenEXR's own serialization of a header, onto our file.
class FileOutput final : public Imf::OStream {
public:
    FileOutput(std::FILE* file, const std::string& name) : Imf::OStream(name.c_str()), file_(file) {}
    void write(const char c[], int n) override {
        if (std::fwrite(c, 1, static_cast<std::size_t>(n), file_) != static_cast<std::size_t>(n))
            throw std::runtime_error(std::strerror(errno));
    }
    uint64_t tellp() override { return static_cast<uint64_t>(ftello(file_)); }
    void seekp(uint64_t position) override { fseeko(file_, static_cast<off_t>(position), SEEK_SET); }

private:
    std::FILE* file_;
};

std::size_t pixel_bytes(Imf::PixelType type) noexcept { return type == Imf::HALF ? 2 : 4; }

exr_pixel_type_t core_pixel_type(Imf::PixelType type) noexcept {
    switch (type) {
        case Imf::UINT: return EXR_PIXEL_UINT;
        case Imf::HALF: return EXR_PIXEL_HALF;
        default: return EXR_PIXEL_FLOAT;
    }
}

// Part attributes a single-part scanline file does without: a copied "tiles" or "type" would
// make it unreadable, and the writer counts its own chunks.
bool part_attribute(const char* name) noexcept {
    for (const char* skipped : {"type", "name", "tiles", "chunkCount", "version"})
        if (std::strcmp(name, skipped) == 0) return true;
    return false;
}

int64_t discard(exr_const_context_t, void*, const void*, uint64_t size, uint64_t, exr_stream_error_func_ptr_t) {
    return static_cast<int64_t>(size);
}

}  // namespace

// What compresses chunks: a deflater per thread, and for RLE and PIZ (and ZIP past the seam) an
// OpenEXRCore context writing the same part into nothing, whose compressors run on its chunks.
struct ScanlineWriter::Compressors {
    std::vector<std::unique_ptr<ZipDeflater>> deflaters;
    CoreMessages messages;
    exr_context_t core = nullptr;
    std::vector<std::vector<unsigned char>> packed;
    ~Compressors() {
        if (core) exr_finish(&core);
    }
};

ScanlineWriter::ScanlineWriter(const std::filesystem::path& path, const Imf::Header& given, int threads)
    : name_(path.string()), threads_(thread_count(threads)), compressors_(std::make_unique<Compressors>()) {
    Imf::Header header;  // its defaults are all required attributes, which the copy overwrites
    for (auto it = given.begin(); it != given.end(); ++it)
        if (!part_attribute(it.name())) header.insert(it.name(), it.attribute());
    header.lineOrder() = Imf::INCREASING_Y;
    compression_ = header.compression();
    lines_ = detail::lines_per_chunk(compression_);
    if (lines_ == 0 || is_lossy(compression_))
        throw Error(name_, {}, fmt::format("cannot write compression '{}': only lossless ones keep IDs",
                                           compression_name(compression_)));
    const Imath::Box2i& dw = header.dataWindow();
    ymin_ = dw.min.y;
    ymax_ = dw.max.y;
    next_y_ = ymin_;
    const auto width = static_cast<std::size_t>(dw.max.x - dw.min.x + 1);
    bool long_names = false;
    for (auto c = header.channels().begin(); c != header.channels().end(); ++c) {
        if (c.channel().xSampling != 1 || c.channel().ySampling != 1)
            throw Error(name_, {}, fmt::format("channel {} is subsampled; this writer writes full-resolution channels",
                                               c.name()));
        const std::size_t bytes = pixel_bytes(c.channel().type);
        slots_.push_back({c.name(), c.channel().type, line_bytes_, bytes});
        line_bytes_ += width * bytes;
        long_names |= std::strlen(c.name()) > kShortExrName;
    }
    if (slots_.empty()) throw Error(name_, {}, "no channel to write");
    // EXR chunk sizes are 32-bit.
    if (static_cast<std::size_t>(lines_) * line_bytes_ > static_cast<std::size_t>(std::numeric_limits<int>::max()))
        throw Error(name_, {}, "one chunk of these rows would hold over 2 GiB, more than EXR's chunk sizes; refused");
    for (auto it = header.begin(); it != header.end(); ++it)
        long_names |= std::strlen(it.name()) > kShortExrName || std::strlen(it.attribute().typeName()) > kShortExrName;
    const int chunks = (ymax_ - ymin_) / lines_ + 1;
    offsets_.assign(static_cast<std::size_t>(chunks), 0);

    const bool zip = compression_ == Imf::ZIP_COMPRESSION || compression_ == Imf::ZIPS_COMPRESSION;
    if (compression_ != Imf::NO_COMPRESSION && !(zip && hand_written_zip())) {
        Compressors& c = *compressors_;
        exr_context_initializer_t init = core_initializer(&c.messages);
        init.write_fn = &discard;
        const Imath::Box2i& d = header.displayWindow();
        const exr_attr_box2i_t display{{d.min.x, d.min.y}, {d.max.x, d.max.y}};
        const exr_attr_box2i_t data{{dw.min.x, dw.min.y}, {dw.max.x, dw.max.y}};
        const exr_attr_v2f_t centre{0.0f, 0.0f};
        int part = 0;
        bool ready = exr_start_write(&c.core, name_.c_str(), EXR_WRITE_FILE_DIRECTLY, &init) == EXR_ERR_SUCCESS &&
                     (!long_names || exr_set_longname_support(c.core, 1) == EXR_ERR_SUCCESS) &&
                     exr_add_part(c.core, nullptr, EXR_STORAGE_SCANLINE, &part) == EXR_ERR_SUCCESS &&
                     exr_initialize_required_attr(c.core, part, &display, &data, 1.0f, &centre, 1.0f,
                                                  EXR_LINEORDER_INCREASING_Y,
                                                  core_compression(compression_)) == EXR_ERR_SUCCESS;
        for (const Slot& s : slots_)
            ready = ready && exr_add_channel(c.core, part, s.name.c_str(), core_pixel_type(s.type),
                                             EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1) == EXR_ERR_SUCCESS;
        if (!ready || exr_write_header(c.core) != EXR_ERR_SUCCESS)
            throw Error(name_, {}, fmt::format("cannot set up OpenEXRCore's {} compressor: {}",
                                               compression_name(compression_),
                                               c.messages.first.empty() ? "OpenEXRCore failed" : c.messages.first));
    }

    file_ = std::fopen(name_.c_str(), "wb");
    if (!file_) throw Error(name_, {}, fmt::format("cannot write: {}", std::strerror(errno)));
    try {
        const std::array<int, 2> start{Imf::MAGIC, Imf::EXR_VERSION | (long_names ? Imf::LONG_NAMES_FLAG : 0)};
        put(start.data(), sizeof start);
        FileOutput out(file_, name_);
        header.writeTo(out, false);
        table_at_ = ftello(file_);
        if (table_at_ < 0) fail(std::strerror(errno));
        put(offsets_.data(), offsets_.size() * sizeof(std::uint64_t));
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        fail(fmt::format("the header: {}", e.what()));
    }
}

ScanlineWriter::~ScanlineWriter() {
    if (file_) std::fclose(file_);
}

const ScanlineWriter::Slot* ScanlineWriter::slot(const std::string& name) const noexcept {
    for (const Slot& s : slots_)
        if (s.name == name) return &s;
    return nullptr;
}

void ScanlineWriter::put(const void* bytes, std::size_t size) {
    if (std::fwrite(bytes, 1, size, file_) != size) fail(std::strerror(errno));
}

void ScanlineWriter::fail(const std::string& step) {
    std::fclose(file_);
    file_ = nullptr;
    throw Error(name_, {}, fmt::format("cannot write: {}", step));
}

void ScanlineWriter::write(int y0, int lines, unsigned char* raw) {
    if (y0 != next_y_ || lines <= 0 || y0 + lines - 1 > ymax_ || (lines % lines_ != 0 && y0 + lines - 1 != ymax_))
        throw Error(name_, {}, fmt::format("rows {} to {} arrived out of order (next row {})", y0, y0 + lines - 1, next_y_));
    Compressors& c = *compressors_;
    const int chunks = (lines + lines_ - 1) / lines_;
    if (c.packed.size() < static_cast<std::size_t>(chunks)) c.packed.resize(static_cast<std::size_t>(chunks));
    c.deflaters.resize(static_cast<std::size_t>(threads_));
    parallel_chunks(0, chunks, 1, threads_, [&](int from, int to, int slot) {
        for (int k = from; k < to; ++k) {
            const int first = y0 + k * lines_;
            const int n = std::min(lines_, ymax_ - first + 1);
            unsigned char* bytes = raw + static_cast<std::size_t>(k) * lines_ * line_bytes_;
            const std::size_t size = static_cast<std::size_t>(n) * line_bytes_;
            std::vector<unsigned char>& out = c.packed[static_cast<std::size_t>(k)];
            if (compression_ == Imf::NO_COMPRESSION) {
                out.assign(bytes, bytes + size);
            } else if (!c.core) {
                std::unique_ptr<ZipDeflater>& deflater = c.deflaters[static_cast<std::size_t>(slot)];
                if (!deflater) deflater = std::make_unique<ZipDeflater>();
                deflater->compress(bytes, size, out);
            } else {
                compress_with_openexr(c.core, 0, first, bytes, size, out);
            }
        }
    });
    for (int k = 0; k < chunks; ++k) {
        const int first = y0 + k * lines_;
        const std::vector<unsigned char>& chunk = c.packed[static_cast<std::size_t>(k)];
        const off_t position = ftello(file_);
        if (position < 0) fail(std::strerror(errno));
        offsets_[static_cast<std::size_t>((first - ymin_) / lines_)] = static_cast<std::uint64_t>(position);
        const std::array<int, 2> prefix{first, static_cast<int>(chunk.size())};
        put(prefix.data(), sizeof prefix);
        put(chunk.data(), chunk.size());
    }
    next_y_ = y0 + lines;
}

void ScanlineWriter::finish() {
    if (next_y_ != ymax_ + 1)
        throw Error(name_, {}, fmt::format("rows {} to {} were never written", next_y_, ymax_));
    if (fseeko(file_, table_at_, SEEK_SET) != 0) fail(std::strerror(errno));
    put(offsets_.data(), offsets_.size() * sizeof(std::uint64_t));
    std::FILE* file = file_;
    file_ = nullptr;
    if (std::fclose(file) != 0) throw Error(name_, {}, fmt::format("cannot write: {}", std::strerror(errno)));
}

}  // namespace cryptomatte::detail
