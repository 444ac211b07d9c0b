#include "exr/chunk_compress.h"

#include <libdeflate.h>

#include <new>
#include <stdexcept>

namespace cryptomatte::detail {

namespace {
constexpr int kDeflateLevel = 4;
}

void split_and_predict(const unsigned char* raw, std::size_t n, unsigned char* out) noexcept {
    const std::size_t half = (n + 1) / 2;
    for (std::size_t i = 0; i < half; ++i) out[i] = raw[2 * i];
    for (std::size_t i = 0; i < n / 2; ++i) out[half + i] = raw[2 * i + 1];
    unsigned char previous = n ? out[0] : 0;
    for (std::size_t i = 1; i < n; ++i) {
        const unsigned char current = out[i];
        out[i] = static_cast<unsigned char>(current - previous + 128);
        previous = current;
    }
}

ZipDeflater::ZipDeflater() : compressor_(libdeflate_alloc_compressor(kDeflateLevel)) {
    if (!compressor_) throw std::bad_alloc();
}

ZipDeflater::~ZipDeflater() { libdeflate_free_compressor(compressor_); }

std::size_t ZipDeflater::deflate(const unsigned char* prepared, std::size_t size, std::vector<unsigned char>& out) {
    const std::size_t bound = libdeflate_zlib_compress_bound(compressor_, size);
    if (out.size() < bound) out.resize(bound);
    return libdeflate_zlib_compress(compressor_, prepared, size, out.data(), bound);
}

void ZipDeflater::compress(const unsigned char* raw, std::size_t size, std::vector<unsigned char>& out) {
    prepared_.resize(size);
    split_and_predict(raw, size, prepared_.data());
    const std::size_t got = deflate(prepared_.data(), size, out);
    if (got == 0 || got >= size) out.assign(raw, raw + size);
    else out.resize(got);
}

void compress_with_openexr(exr_context_t context, int part, int y, unsigned char* raw, std::size_t size,
                           std::vector<unsigned char>& out) {
    exr_chunk_info_t info{};
    if (exr_write_scanline_chunk_info(context, part, y, &info) != EXR_ERR_SUCCESS)
        throw std::runtime_error("no chunk");
    exr_encode_pipeline_t pipe = EXR_ENCODE_PIPELINE_INITIALIZER;
    if (exr_encoding_initialize(context, part, &info, &pipe) != EXR_ERR_SUCCESS)
        throw std::runtime_error("no pipeline");
    // The raw bytes stay the caller's: taken back before OpenEXRCore frees the pipeline's buffers.
    struct Release {
        exr_context_t context;
        exr_encode_pipeline_t& pipe;
        const void* raw;
        ~Release() {
            if (pipe.compressed_buffer == raw) {
                pipe.compressed_buffer = nullptr;
                pipe.compressed_alloc_size = 0;
            }
            pipe.packed_buffer = nullptr;
            pipe.packed_alloc_size = 0;
            exr_encoding_destroy(context, &pipe);
        }
    } release{context, pipe, raw};
    if (exr_encoding_choose_default_routines(context, part, &pipe) != EXR_ERR_SUCCESS || !pipe.compress_fn)
        throw std::runtime_error("no compressor");
    pipe.packed_buffer = raw;
    pipe.packed_bytes = size;
    pipe.packed_alloc_size = size;
    if (pipe.compress_fn(&pipe) != EXR_ERR_SUCCESS || !pipe.compressed_buffer)
        throw std::runtime_error("not compressed");
    if (pipe.compressed_bytes == 0 || pipe.compressed_bytes >= size) out.assign(raw, raw + size);
    else {
        const auto* from = static_cast<const unsigned char*>(pipe.compressed_buffer);
        out.assign(from, from + pipe.compressed_bytes);
    }
}

}  // namespace cryptomatte::detail
