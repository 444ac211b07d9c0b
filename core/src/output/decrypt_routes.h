// The ways write_decrypt writes (extract.h), chosen once by plan_decrypt: each route has one home
// in core/src/output/decrypt_<route>.cpp. Every refusal (format, path, names) happens in the plan,
// before any pixel is computed.
#pragma once

#include <cryptomatte/extract.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace cryptomatte::detail {

enum class DecryptRoute {
    OneImage,  // a PNG or TIFF of every channel: computed whole, written by OpenImageIO
    Channels,  // one EXR part, a full-frame channel per name, written from each matte's box
    Streamed,  // the same layout, its rows streamed band by band: the boxes are over the budget
    Parts,     // one EXR part per name, cropped to its matte's box
    Files,     // one file per name (a {name} pattern), written in parallel
};

// A checked request and the route it takes.
struct DecryptJob {
    DecryptJob(const CryptomatteFile& file, const CryptomatteType& type, const DecryptRequest& request, int threads)
        : file(file), type(type), request(request), threads(threads) {}

    const CryptomatteFile& file;
    const CryptomatteType& type;
    const DecryptRequest& request;
    WriteOptions write;                       // request.write, protecting the inputs
    ImageFormat format = ImageFormat::Exr;    // of request.output
    std::vector<std::filesystem::path> files;  // the outputs: one, or one per channel
    std::vector<IdSet> sets;                  // each channel's IDs
    std::vector<Box> boxes;                   // each channel's matte box (not for OneImage)
    Box window;                               // the region, or the display window
    DecryptRoute route = DecryptRoute::Channels;
    int threads = 0;
};

// Checks `request` (throws Error before any work) and chooses its route: Streamed when the
// boxes would hold more than 2 GiB (CRYPTOMATTE_BOX_BUDGET_MB), reported as the chunk writer's
// decline "boxes-over-budget".
DecryptJob plan_decrypt(const CryptomatteFile& file, const CryptomatteType& type, const DecryptRequest& request,
                        int threads);

// The routes. Each returns the names whose matte is 0 everywhere when it knows them.
std::vector<std::string> write_decrypt_one_image(const DecryptJob& job);
std::vector<std::string> write_decrypt_channels(const DecryptJob& job);
std::vector<std::string> write_decrypt_streamed(const DecryptJob& job);
std::vector<std::string> write_decrypt_parts(const DecryptJob& job);
std::vector<std::string> write_decrypt_files(const DecryptJob& job);

// The mattes of the job's channels, each cropped to its box, with its provenance metadata
// (cryptomatteMatte/source, layer, name); the names of the empty ones added to `empty`.
std::vector<FloatImage> cropped_decrypt_mattes(const DecryptJob& job, std::vector<std::string>& empty);

// The metadata of one image of every channel: its source and which name each channel holds.
std::map<std::string, std::string> decrypt_header_metadata(const DecryptJob& job);

}  // namespace cryptomatte::detail
