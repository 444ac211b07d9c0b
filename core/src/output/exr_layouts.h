// The EXR layouts of many mattes that write_decrypt's routes write (one part of many
// channels, one part per matte, rows streamed), and the name limits every EXR writer checks.
// Written through the chunk writer where it can (exr/chunk_writer.h), else OpenEXR's; each
// output appears whole or not at all, as with write_image.
#pragma once

#include <cryptomatte/image.h>
#include <cryptomatte/image_io.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

// EXR names (channels, attributes, parts) hold at most this many bytes: OpenEXR's long-name
// limit. Names over 31 bytes, as real manifest names are, are written with the long-name flag.
inline constexpr std::size_t kMaxExrNameBytes = 255;

// Throws Error(output, {}, "the channel name '...' is 262 bytes; EXR names hold at most 255, ...")
// when `name` is longer than an EXR holds; `what` says which name ("channel", "attribute",
// "part"). Every EXR writer checks its names before any work, so no name is ever cut short.
void check_exr_name(const std::filesystem::path& output, std::string_view name, std::string_view what);

// One EXR part per image, part i named `part_names[i]` (unique), each with its own data window,
// channels and string attributes, and the same display window. EXR has no empty data window:
// an image with none is written as one pixel of 0 at the display window's corner. The file
// appears whole or not at all, as with write_image.
void write_exr_parts(const std::filesystem::path& path, const std::vector<FloatImage>& parts,
                     const std::vector<std::string>& part_names, const WriteOptions& options = {},
                     int threads = 0);

// One EXR part with one channel per image: channel `names[i]` holds images[i]'s first channel
// over images[i].window and 0 elsewhere in `window` (an image without a window: 0 everywhere).
// The single-part layout of many cropped mattes, written without ever holding the frame of
// every channel: ZIP and ZIPS outputs cost what the windows hold, other compressions are
// packed a batch of chunks at a time (through OpenEXR's writer, 16 rows at a time, when core's
// chunk writer is off). The file appears whole or not at all.
void write_exr_channels(const std::filesystem::path& path, const Box& window, const Box& display_window,
                        const std::vector<FloatImage>& images, const std::vector<std::string>& names,
                        const std::map<std::string, std::string>& metadata, const WriteOptions& options = {},
                        int threads = 0);

// A float EXR written block by block of rows, for images too large to hold: rows arrive
// in order (as stream_mattes() gives them) and go straight to the file. The file appears
// only on commit(); a writer destroyed without it leaves nothing behind.
class ExrStreamWriter {
public:
    // `window` is the data window the blocks will cover; `channels` their names.
    ExrStreamWriter(const std::filesystem::path& path, const Box& window, const Box& display_window,
                    std::vector<std::string> channels,
                    const std::map<std::string, std::string>& metadata, const WriteOptions& options = {},
                    int threads = 0);
    ~ExrStreamWriter();
    ExrStreamWriter(const ExrStreamWriter&) = delete;
    ExrStreamWriter& operator=(const ExrStreamWriter&) = delete;

    void write(const FloatImage& block);
    void commit();

private:
    struct State;
    std::unique_ptr<State> state_;
};

}  // namespace cryptomatte
