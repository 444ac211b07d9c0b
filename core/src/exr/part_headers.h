// Internal: what core reads of a file's part headers, read once when it is opened. OpenEXRCore
// reads them when it can: a string attribute costs it one copy, where OpenEXR's C++ reader reads
// one a byte at a time (0.6 s for the 50 MB manifest of a million names) and parses the whole
// header again for every reader opened. OpenEXR's reader reads the rest, or says what is wrong.
#pragma once

#include <cryptomatte/file.h>
#include <cryptomatte/image.h>

#include <ImfCompression.h>

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace cryptomatte::detail {

class CoreReadContext;
class ExrInput;

struct PartChannel {
    std::string name;
    ChannelType type = ChannelType::Float;
    int x_sampling = 1;
    int y_sampling = 1;
};

struct PartHeader {
    std::optional<std::string> name;  // the part's name attribute
    Box data_window;
    Box display_window;
    Imf::Compression compression = Imf::NO_COMPRESSION;
    bool image = true;  // a scanline or tiled image, not deep data
    std::vector<PartChannel> channels;
    // The string attributes, sorted by name. The views point into `FileHeaders::source`.
    std::vector<std::pair<std::string_view, std::string_view>> strings;
};

struct FileHeaders {
    std::vector<PartHeader> parts;
    std::shared_ptr<const void> source;  // what the attribute views point into
};

struct HeaderCheck;

// The headers as OpenEXRCore read them, or null where OpenEXR's reader would read them
// differently or refuse them: Core complained while it read on; the version flags say a
// single-part file's type other than Core's; OpenEXR's checks of a header (sanityCheck) or of
// a multi-part file's parts (unique names; the same display window, pixel aspect ratio, time
// code and chromaticities) fail. `check` is what check_header_sizes found.
std::shared_ptr<const FileHeaders> read_file_headers(std::shared_ptr<const CoreReadContext> core,
                                                     const HeaderCheck& check);
// The headers as OpenEXR's reader read them: the strings copied, so the reader (and its open
// file) need not live on.
std::shared_ptr<const FileHeaders> read_file_headers(const ExrInput& exr);

}  // namespace cryptomatte::detail
