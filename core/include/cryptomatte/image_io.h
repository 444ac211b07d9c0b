// Reading and writing plain images: float EXR through OpenEXR, other formats (PNG, TIFF, ...) through
// OpenImageIO. Writes go to a temporary file beside the target and are renamed into
// place, so a failure never leaves a half-written output.
#pragma once

#include <cryptomatte/image.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace cryptomatte {

// Reads every channel of an image as float: EXR through OpenEXR (the first part, with
// its windows and string attributes), anything else through OpenImageIO.
FloatImage read_image(const std::filesystem::path& path);

// The EXR compressions writers take: none, rle, zips, zip, piz. The lossy ones round IDs.
const std::vector<std::string>& lossless_compressions();

struct WriteOptions {
    // Outputs that must not be overwritten (the inputs); refused with an Error.
    std::vector<std::filesystem::path> inputs;
    // EXR outputs: none, rle, zips, zip or piz (lossy ones are refused). Mattes of many
    // names are mostly zero, which rle writes several times faster than zip.
    std::string compression = "zip";
    // EXR outputs compress on this many threads; 0 means every core.
    int threads = 0;
};

// Throws the Error write_image() would for an output that cannot be written (an input,
// a directory, a missing folder), so hosts can refuse it before doing the work.
void check_output_path(const std::filesystem::path& path, const WriteOptions& options = {});

// The whole display window is written; pixels outside `image.window` are 0.
void write_image(const std::filesystem::path& path, const FloatImage& image,
                 const WriteOptions& options = {});

// A float EXR written block by block of rows, for images too large to hold: rows arrive
// in order (as stream_mattes() gives them) and go straight to the file. The file appears
// only on commit(); a writer destroyed without it leaves nothing behind.
class ExrStreamWriter {
public:
    // `window` is the data window the blocks will cover; `channels` their names.
    ExrStreamWriter(const std::filesystem::path& path, const Box& window, const Box& display_window,
                    std::vector<std::string> channels,
                    const std::map<std::string, std::string>& metadata, const WriteOptions& options = {});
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
