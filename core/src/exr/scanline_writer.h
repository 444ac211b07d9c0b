// Internal: a whole single-part scanline EXR written band by band of rows, for the commands
// that rewrite files (repack): any channels of any pixel type, and every attribute of an
// Imf::Header, which OpenEXR itself serializes, so attributes of every type are copied exactly.
// Rows arrive in order, in EXR's own chunk layout (each line holds each channel's pixels in
// turn, channels in name order), so a reader can decode straight into them. Chunks are
// compressed in parallel (chunk_compress.h): ZIP and ZIPS by libdeflate, RLE and PIZ by
// OpenEXRCore's compressors, none as they are. Memory is one band, whatever the frame.
#pragma once

#include <ImfHeader.h>
#include <ImfPixelType.h>
#include <openexr.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace cryptomatte::detail {

class ScanlineWriter {
public:
    // Where one channel's pixels sit in a line.
    struct Slot {
        std::string name;
        Imf::PixelType type = Imf::FLOAT;
        std::size_t offset = 0;  // bytes from the line's start
        std::size_t bytes = 4;   // per pixel
    };

    // `header` holds the channels (sampling 1), the data window and a lossless compression; its
    // line order is written as increasing Y and part attributes (type, name, tiles, chunkCount)
    // are left out. Throws Error naming `path` when it cannot be written.
    ScanlineWriter(const std::filesystem::path& path, const Imf::Header& header, int threads);
    ~ScanlineWriter();
    ScanlineWriter(const ScanlineWriter&) = delete;
    ScanlineWriter& operator=(const ScanlineWriter&) = delete;

    int lines_per_chunk() const noexcept { return lines_; }
    std::size_t line_bytes() const noexcept { return line_bytes_; }
    const std::vector<Slot>& slots() const noexcept { return slots_; }
    // The slot of channel `name`, or null.
    const Slot* slot(const std::string& name) const noexcept;

    // Rows y0 .. y0 + lines - 1, the next ones: `raw` holds lines × line_bytes() bytes, and
    // `lines` is a multiple of lines_per_chunk() except at the data window's end. The bytes may
    // be used as scratch space.
    void write(int y0, int lines, unsigned char* raw);
    // Writes the chunk offsets and closes the file; Error naming the file when it fails.
    void finish();

private:
    void put(const void* bytes, std::size_t size);
    [[noreturn]] void fail(const std::string& step);

    std::string name_;
    std::FILE* file_ = nullptr;
    int threads_ = 0;
    int ymin_ = 0, ymax_ = 0;
    int next_y_ = 0;
    int lines_ = 1;
    std::size_t line_bytes_ = 0;
    std::vector<Slot> slots_;
    Imf::Compression compression_ = Imf::NO_COMPRESSION;
    long long table_at_ = 0;
    std::vector<std::uint64_t> offsets_;
    struct Compressors;
    std::unique_ptr<Compressors> compressors_;
};

}  // namespace cryptomatte::detail
