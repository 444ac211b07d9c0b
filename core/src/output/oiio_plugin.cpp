// The OpenImageIO writer, built as a plugin module (see oiio_plugin.h).
#include "output/oiio_plugin.h"

#include "ascii.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace {

void set_error(char* error, std::size_t size, const std::string& message) {
    if (size == 0) return;
    const std::size_t n = std::min(size - 1, message.size());
    std::memcpy(error, message.data(), n);
    error[n] = '\0';
}

std::string lower_extension(const std::string& path) {
    const auto dot = path.rfind('.');
    return cryptomatte::detail::ascii_lower(dot == std::string::npos ? std::string() : path.substr(dot));
}

// One image at a time, and the hosts do their own threading: OpenImageIO's worker pool would
// only add threads still alive at exit (where LeakSanitizer's tracer has crashed on them).
void use_calling_thread_only() {
    static const bool done = OIIO::attribute("threads", 1);
    (void)done;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) int cryptomatte_oiio_write_v1(
    const CryptomatteOiioImage* image, char* error, std::size_t error_size) {
    use_calling_thread_only();
    try {
        const std::string ext = lower_extension(image->path);
        // PNG keeps 16 bits of the matte, JPEG can only hold 8; the rest take float.
        OIIO::TypeDesc format = OIIO::TypeDesc::FLOAT;
        if (ext == ".png") format = OIIO::TypeDesc::UINT16;
        else if (ext == ".jpg" || ext == ".jpeg") format = OIIO::TypeDesc::UINT8;
        for (int i = 0; i < image->metadata_count; ++i)
            if (ext == ".png" && std::string_view(image->metadata_keys[i]) == CRYPTOMATTE_PNG_BITS_KEY &&
                std::string_view(image->metadata_values[i]) == "8")
                format = OIIO::TypeDesc::UINT8;
        OIIO::ImageSpec spec(image->width, image->height, image->channels, format);
        spec.channelnames.assign(image->channel_names, image->channel_names + image->channels);
        if (image->channels == 1) spec.channelnames = {"Y"};
        for (int i = 0; i < image->metadata_count; ++i) {
            const std::string_view key = image->metadata_keys[i];
            // Our hints to the writer, never attributes of the file.
            if (key == CRYPTOMATTE_PNG_COMPRESSION_KEY)
                spec.attribute("png:compressionLevel", std::atoi(image->metadata_values[i]));
            else if (!key.starts_with(CRYPTOMATTE_HINT_PREFIX))
                spec.attribute(image->metadata_keys[i], image->metadata_values[i]);
        }

        auto out = OIIO::ImageOutput::create(image->path);
        if (!out) {
            set_error(error, error_size, "cannot write this format: " + OIIO::geterror());
            return 1;
        }
        if (!out->open(image->path, spec) ||
            !out->write_image(OIIO::TypeDesc::FLOAT, image->pixels) || !out->close()) {
            set_error(error, error_size, "cannot write: " + out->geterror());
            return 1;
        }
        return 0;
    } catch (const std::exception& e) {
        set_error(error, error_size, std::string("cannot write: ") + e.what());
        return 1;
    }
}

extern "C" __attribute__((visibility("default"))) int cryptomatte_oiio_read_v1(
    const char* path, void* context, CryptomatteOiioAllocate allocate, char* error,
    std::size_t error_size) {
    use_calling_thread_only();
    try {
        auto in = OIIO::ImageInput::open(path);
        if (!in) {
            set_error(error, error_size, "cannot read: " + OIIO::geterror());
            return 1;
        }
        const OIIO::ImageSpec& spec = in->spec();
        std::vector<const char*> names;
        for (const std::string& n : spec.channelnames) names.push_back(n.c_str());
        float* pixels = allocate(context, spec.width, spec.height, spec.nchannels, names.data());
        if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels)) {
            set_error(error, error_size, "cannot read: " + in->geterror());
            return 1;
        }
        return 0;
    } catch (const std::exception& e) {
        set_error(error, error_size, std::string("cannot read: ") + e.what());
        return 1;
    }
}
