// Internal: opening EXRs through OpenEXR with errors in the library's convention.
#pragma once

#include <cryptomatte/error.h>
#include <cryptomatte/image.h>
#include "layers.h"

#include <ImfCompression.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfMultiPartInputFile.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {
class CryptomatteFile;
}

namespace cryptomatte::detail {

// An EXR held in memory, read through OpenEXR's stream interface (fuzzing, Python bytes).
// It is deliberately not "memory-mapped": OpenEXR 3.1 then decodes straight from the stream's
// bytes, and an uncompressed chunk that claims fewer bytes than its lines hold makes it read
// past the end of them (found by fuzz_exr). Copied chunks land in buffers of the full size.
class MemoryStream final : public Imf::IStream {
public:
    MemoryStream(std::shared_ptr<const std::string> bytes, const std::string& name);
    bool read(char c[], int n) override;
    uint64_t tellg() override { return position_; }
    void seekg(uint64_t position) override { position_ = position; }

private:
    std::shared_ptr<const std::string> bytes_;
    uint64_t position_ = 0;
};

// A file read through a buffer of its own. OpenEXR 3.1 reads a string attribute a byte at a
// time through its stream, and its std::ifstream stream costs ~20 ns a call: 1.6 s for the
// 50 MB manifest of a million names, where this costs a copy from the buffer.
class BufferedFileStream final : public Imf::IStream {
public:
    explicit BufferedFileStream(const std::filesystem::path& path);  // throws Error naming it
    ~BufferedFileStream() override;
    BufferedFileStream(const BufferedFileStream&) = delete;
    BufferedFileStream& operator=(const BufferedFileStream&) = delete;
    bool read(char c[], int n) override;
    uint64_t tellg() override { return position_; }
    void seekg(uint64_t position) override { position_ = position; }
    void clear() override {}

private:
    void fill();

    int fd_ = -1;
    uint64_t size_ = 0;
    uint64_t position_ = 0;
    std::vector<char> buffer_;
    uint64_t buffer_start_ = 0;  // the file offset of buffer_[0]
    std::size_t buffered_ = 0;   // bytes valid in buffer_
};

// An opened EXR and the stream it reads from.
class ExrInput {
public:
    Imf::MultiPartInputFile& operator*() const noexcept { return *file_; }
    Imf::MultiPartInputFile* operator->() const noexcept { return file_.get(); }
    explicit operator bool() const noexcept { return file_ != nullptr; }

private:
    friend ExrInput open_exr(const std::filesystem::path&);
    friend ExrInput open_exr_memory(std::shared_ptr<const std::string>, const std::string&);
    std::unique_ptr<Imf::IStream> stream_;
    std::unique_ptr<Imf::MultiPartInputFile> file_;
};

// Windows over this many pixels are refused before anything is allocated for them.
inline constexpr long long kMaxPixels = 1LL << 30;
// Tiles over this many pixels are refused unless the image is larger (real files use 64x64 to
// 256x256): OpenEXR allocates a tile per channel up front (a 4x7602180 tile, found by fuzz_exr).
// A string attribute of an image's metadata that no writer copies: the part type, which the
// writer sets for what it writes (a "tiledimage" copied from a source would make a scanline
// output unreadable, and OpenEXRCore refuses to set it at all).
inline bool set_by_the_writer(std::string_view attribute) noexcept { return attribute == "type"; }

// EXR names (channels, attributes, parts) longer than this need the file's long-name flag.
inline constexpr std::size_t kShortExrName = 31;

inline constexpr std::uint64_t kMaxTilePixels = std::uint64_t(1) << 22;

// Checks that `path` is a readable regular file with the EXR magic number and a header whose
// sizes fit (check_header_sizes), then opens it. Throws Error naming the file otherwise.
ExrInput open_exr(const std::filesystem::path& path);
ExrInput open_exr_memory(std::shared_ptr<const std::string> bytes, const std::string& name);
// What check_header_sizes found beyond its refusals.
struct HeaderCheck {
    // Only OpenEXR's reader reads this header as the other hosts do: it repeats an attribute
    // (OpenEXR keeps the last one, OpenEXRCore the first), or holds what the check leaves to
    // OpenEXR (a version, a size or flags it refuses itself).
    bool openexr_only = false;
    // The version field: its flags say tiled (0x200), non-image (0x800) and multi-part (0x1000).
    std::int32_t version = 0;
};
// Before OpenEXR reads a header, and allocates what it claims: refuses (Error naming `name`)
// an attribute larger than the bytes left in the file, a data or display window over
// kMaxPixels, and offset tables that cannot fit in the file. `read(at, n, out)` copies up to
// n bytes at offset `at` and returns how many it copied. Anything else is left to OpenEXR.
HeaderCheck check_header_sizes(const std::function<std::size_t(std::uint64_t, std::size_t, char*)>& read,
                               std::uint64_t size, const std::string& name);
// open_exr's checks alone, before any reader reads the header.
HeaderCheck check_exr_file(const std::filesystem::path& path);
HeaderCheck check_exr_bytes(const std::string& bytes, const std::string& name);
// The file's own bytes when it was opened from memory, else its path.
ExrInput open_exr(const CryptomatteFile& file);

// Reads rows [y0, y1] of `channels` into `planes` (one per channel, each `window.width()`
// floats a row, row y0 first). Pixels a part does not hold are left as they are.
// Errors name `file` and `type` (the Cryptomatte type).
void read_channel_rows(Imf::MultiPartInputFile& exr, const std::vector<ChannelRef>& channels,
                       const Box& window, int y0, int y1, const std::vector<float*>& planes,
                       const std::string& file, const std::string& type);

// The name an image gives channel `channel` of a part named `part_name`: its own, or, when an
// earlier part already gave that name (recorded in `seen`), "<part name>.<channel>". Empty when
// the name is taken either way (a part without a name repeating a channel).
std::string claim_channel_name(std::set<std::string>& seen, const std::optional<std::string>& part_name,
                               const std::string& channel);

// Throws Error(file, "the parts' data windows span WxH pixels together, over N; refused") when
// the union of several parts' windows is over kMaxPixels: each part's own window is checked
// when the header is read, but two small ones far apart would span an enormous image.
void refuse_huge_union(const Box& window, const std::string& file);

// EXR windows and ours.
inline Box to_box(const Imath::Box2i& b) noexcept { return Box{b.min.x, b.min.y, b.max.x, b.max.y}; }
// A header with these windows and compression, for every writer.
Imf::Header exr_header(const Box& display, const Box& window, Imf::Compression compression);

}  // namespace cryptomatte::detail
