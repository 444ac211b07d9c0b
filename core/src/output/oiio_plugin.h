// Internal: the C interface of the OpenImageIO plugin (writing and reading non-EXR images). OpenImageIO pulls in some
// 250 shared libraries (0.4 s per process here), so core loads it with dlopen only when a
// non-EXR output is written; EXR-only runs start in milliseconds.
#pragma once

#include <cstddef>

// The plugin folder of the installed package, for its consumers: cryptomatteConfig.cmake
// compiles a definition into every target that links cryptomatte::core. Weak, so elsewhere it
// is null.
extern "C" const char* cryptomatte_package_plugin_dir() __attribute__((weak));

extern "C" {

struct CryptomatteOiioImage {
    const char* path;
    const float* pixels;  // interleaved, width * height * channels
    int width;
    int height;
    int channels;
    const char* const* channel_names;
    // String attributes to write, but for the hints (CRYPTOMATTE_HINT_PREFIX): "8" bits asks a
    // PNG for 8 bits per channel (exact bytes, as COCO's panoptic PNGs hold ids), where mattes
    // take 16.
    int metadata_count;
    const char* const* metadata_keys;
    const char* const* metadata_values;
};

// Returns 0 on success; otherwise writes a message into `error`.
typedef int (*CryptomatteOiioWrite)(const CryptomatteOiioImage* image, char* error,
                                    std::size_t error_size);

// Gives the image's size and channel names to `allocate`, which returns the buffer to
// fill with interleaved floats. Returns 0 on success; otherwise writes `error`.
typedef float* (*CryptomatteOiioAllocate)(void* context, int width, int height, int channels,
                                          const char* const* channel_names);
typedef int (*CryptomatteOiioRead)(const char* path, void* context,
                                   CryptomatteOiioAllocate allocate, char* error,
                                   std::size_t error_size);

// Metadata keys of this prefix are hints to the writer, never written into the file:
// CRYPTOMATTE_PNG_BITS_KEY "8" (else 16), CRYPTOMATTE_PNG_COMPRESSION_KEY zlib's level 0-9.
#define CRYPTOMATTE_HINT_PREFIX "cryptomatte:"
#define CRYPTOMATTE_PNG_BITS_KEY "cryptomatte:pngBits"
#define CRYPTOMATTE_PNG_COMPRESSION_KEY "cryptomatte:pngCompression"

#define CRYPTOMATTE_OIIO_WRITE_SYMBOL "cryptomatte_oiio_write_v1"
#define CRYPTOMATTE_OIIO_READ_SYMBOL "cryptomatte_oiio_read_v1"
}
