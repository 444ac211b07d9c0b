// Reading and writing plain images: float EXR through OpenEXR, other formats (PNG, TIFF, ...) through
// OpenImageIO. Writes go to a temporary file beside the target and are renamed into
// place, so a failure never leaves a half-written output.
#pragma once

#include <cryptomatte/image.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace cryptomatte {

// Reads every channel of an image as float: EXR through OpenEXR (every part, over the union of
// their data windows, with the first part's string attributes; a channel name that an earlier
// part has is read as "<part name>.<channel>"), anything else through OpenImageIO.
FloatImage read_image(const std::filesystem::path& path);

// The EXR compressions writers take: none, rle, zips, zip, piz. The lossy ones round IDs.
const std::vector<std::string>& lossless_compressions();

struct WriteOptions {
    // Outputs that must not be overwritten (the inputs); refused with an Error.
    std::vector<std::filesystem::path> inputs;
    // EXR outputs: none, rle, zips, zip or piz (lossy ones are refused). zip and zips cost
    // what the pixels hold, not every zero, in core's chunk writer.
    std::string compression = "zip";
    // EXR outputs in half floats, which round mattes to 11 significant bits: smaller files,
    // for hosts that want them; off by default, so mattes stay exact.
    bool half = false;
};

// Writers end with `threads`, the threads an EXR output compresses on (0: every core).

// The output formats, chosen by extension (any case): .exr, .png, .tif/.tiff.
enum class ImageFormat { Exr, Png, Tiff };

// The format `path`'s extension names; throws Error(path, {}, "unknown output extension .foo
// (use .exr, .png, .tif)") for any other, so a host never writes a format nobody asked for.
ImageFormat output_format(const std::filesystem::path& path);

// What an output will hold, to check before any work that its format can hold it.
struct OutputContent {
    std::size_t channels = 1;  // 0: not known yet
    bool cryptomatte = false;  // rank channels and manifests: only EXR holds them
};

// The format of `path` (as output_format), or the Error saying why it cannot hold what
// `what` (the command or node, e.g. "key") writes: "key writes 44 channels; only .exr holds
// them", or "... writes Cryptomatte ranks and manifests; only .exr holds them" when the count
// is not known yet. PNG holds 1 to 4 channels; TIFF any number; Cryptomatte types only EXR.
// For PNG and TIFF it also loads the OpenImageIO plugin (load_image_plugin).
ImageFormat check_output_format(const std::filesystem::path& path, std::string_view what,
                                const OutputContent& content);

// Loads the OpenImageIO plugin that writes and reads PNG and TIFF, once per process; throws
// Error(output, {}, "the OpenImageIO plugin was not found (tried ...)") when it cannot. The plugin
// is found beside the running program or module, wherever it was installed or moved to, or in
// $CRYPTOMATTE_PLUGIN_DIR. Call it on the host's thread before writing images in parallel
// (check_output_format does): a worker thread that dlopens OpenImageIO's dependencies leaves
// threads and allocations that crash LeakSanitizer's tracer at exit.
void load_image_plugin(const std::filesystem::path& output = {});

// Whether `path` is a finished output: it exists and reads back whole (an EXR by its headers
// and chunk tables, every chunk present, without decoding; other formats by decoding them).
// A partial file is not; for farms that retry a task and keep what is done (--skip-existing).
bool output_complete(const std::filesystem::path& path);

// EXR names (channels, attributes, parts) hold at most this many bytes: OpenEXR's long-name
// limit. Names over 31 bytes, as real manifest names are, are written with the long-name flag.
inline constexpr std::size_t kMaxExrNameBytes = 255;

// Throws Error(output, {}, "the channel name '...' is 262 bytes; EXR names hold at most 255, ...")
// when `name` is longer than an EXR holds; `what` says which name ("channel", "attribute",
// "part"). Every EXR writer checks its names before any work, so no name is ever cut short.
void check_exr_name(const std::filesystem::path& output, std::string_view name, std::string_view what);

// What one file name holds on Linux's file systems (NAME_MAX).
inline constexpr std::size_t kMaxFileNameBytes = 255;

// Throws the Error write_image() would for an output that cannot be written (an input,
// a directory, a file name over kMaxFileNameBytes, a folder that cannot be made), so hosts can
// refuse it before doing the work. Makes the output's missing folders, as Nuke's Write node
// does with "create directories": every writer calls it, so {name}, sequence and diff outputs
// get their folders too.
void check_output_path(const std::filesystem::path& path, const WriteOptions& options = {});

// The whole display window is written; pixels outside `image.window` are 0. The format
// is the extension's (check_output_format); errors name `path`, never the temporary file.
void write_image(const std::filesystem::path& path, const FloatImage& image,
                 const WriteOptions& options = {}, int threads = 0);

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
