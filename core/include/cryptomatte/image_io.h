// Reading and writing plain images: float EXR through OpenEXR, other formats (PNG, TIFF, ...) through
// OpenImageIO. Writes go to a temporary file beside the target and are renamed into
// place, so a failure never leaves a half-written output, not even when the process is
// interrupted (remove_unfinished_outputs_on_signals).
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

// Refuses a lossy or unknown compression `name` before any work: Error naming `output`
// ("compression 'dwaa' is lossy and would corrupt the IDs; use one of none, rle, ...").
void check_lossless_compression(const std::string& name, const std::filesystem::path& output);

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

// Interrupted runs leave nothing behind. Every output is written to a hidden temporary file
// beside its target and renamed into place when whole; a process killed by Ctrl-C or a farm's
// SIGTERM would leave that temporary behind, gigabytes of it for --all at 4K.
//
// For hosts that may be interrupted (a command line, a farm job), once at start: SIGINT,
// SIGTERM and SIGHUP then remove the temporary files of the outputs still being written, and
// the process ends by that signal, as it would have. Outputs already renamed into place are
// whole and stay. Hosts with signal handling of their own (Python, a GUI) do not call it.
void remove_unfinished_outputs_on_signals();

}  // namespace cryptomatte
