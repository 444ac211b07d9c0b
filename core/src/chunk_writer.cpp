#include "chunk_writer.h"

#include <cryptomatte/parallel.h>

#include <libdeflate.h>
#include <openexr.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <string_view>
#include <system_error>
#include <vector>

namespace cryptomatte::detail {

namespace {

// libdeflate's level 4: within a few percent of zlib's default size on mattes, several times
// faster.
constexpr int kDeflateLevel = 4;

// OpenEXR's ZIP preparation: the even bytes, then the odd ones, then each byte replaced by
// its difference from the one before, plus 128 (the decoder's undo_predictor and interleave
// reverse it).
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

}  // namespace

bool chunk_writer_enabled() noexcept {
    const char* choice = std::getenv("CRYPTOMATTE_WRITER");
    return !choice || std::string_view(choice) != "openexr";
}

bool write_exr_chunks(const std::filesystem::path& path, const FloatImage& image, Imf::Compression compression,
                      int threads) noexcept {
    if (!chunk_writer_enabled() || image.window.empty() || image.channels.empty() ||
        (compression != Imf::ZIP_COMPRESSION && compression != Imf::ZIPS_COMPRESSION))
        return false;
    const Box& w = image.window;
    const Box& d = image.display_window.empty() ? w : image.display_window;
    const int lines = compression == Imf::ZIP_COMPRESSION ? 16 : 1;
    const auto width = static_cast<std::size_t>(w.width());
    const std::size_t channels = image.channels.size();
    const std::size_t line_bytes = channels * width * sizeof(float);
    const int chunks = (w.height() + lines - 1) / lines;
    exr_context_t context = nullptr;
    try {
        // EXR lines hold the channels in name order (strcmp's, as OpenEXR sorts them).
        std::vector<std::size_t> order(channels);
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
            return std::strcmp(image.channels[a].c_str(), image.channels[b].c_str()) < 0;
        });
        for (std::size_t i = 1; i < channels; ++i)
            if (image.channels[order[i]] == image.channels[order[i - 1]]) return false;  // OpenEXR says why

        // Every chunk packed first, in parallel, then written in order.
        std::vector<std::vector<unsigned char>> packed(static_cast<std::size_t>(chunks));
        std::atomic<bool> ok{true};
        parallel_for(0, chunks, std::max(1, threads), [&](int from, int to) {
            libdeflate_compressor* deflater = libdeflate_alloc_compressor(kDeflateLevel);
            if (!deflater) {
                ok = false;
                return;
            }
            std::vector<unsigned char> raw, prepared, deflated;
            for (int k = from; k < to && ok.load(std::memory_order_relaxed); ++k) {
                const int y0 = w.ymin + k * lines;
                const int n = std::min(lines, w.ymax - y0 + 1);
                const std::size_t size = static_cast<std::size_t>(n) * line_bytes;
                raw.resize(size);
                for (int l = 0; l < n; ++l)
                    for (std::size_t c = 0; c < channels; ++c)
                        std::memcpy(raw.data() + static_cast<std::size_t>(l) * line_bytes + c * width * sizeof(float),
                                    image.plane(order[c]) + image.index(w.xmin, y0 + l), width * sizeof(float));
                prepared.resize(size);
                split_and_predict(raw.data(), size, prepared.data());
                // Deflated into the worker's buffer, kept at the size it holds: a chunk's own
                // allocation of the bound each time faulted in fresh pages.
                const std::size_t bound = libdeflate_zlib_compress_bound(deflater, size);
                if (deflated.size() < bound) deflated.resize(bound);
                const std::size_t got = libdeflate_zlib_compress(deflater, prepared.data(), size, deflated.data(), bound);
                std::vector<unsigned char>& out = packed[static_cast<std::size_t>(k)];
                if (got == 0 || got >= size) out.assign(raw.begin(), raw.end());  // stored as it is
                else out.assign(deflated.begin(), deflated.begin() + static_cast<std::ptrdiff_t>(got));
            }
            libdeflate_free_compressor(deflater);
        }, 1);
        if (!ok) return false;

        exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
        init.error_handler_fn = [](exr_const_context_t, exr_result_t, const char*) {};  // OpenEXR's writer reports
        const std::string name = path.string();
        int part = 0;
        const exr_attr_box2i_t display{{d.xmin, d.ymin}, {d.xmax, d.ymax}};
        const exr_attr_box2i_t data{{w.xmin, w.ymin}, {w.xmax, w.ymax}};
        const exr_attr_v2f_t centre{0.0f, 0.0f};
        bool written = exr_start_write(&context, name.c_str(), EXR_WRITE_FILE_DIRECTLY, &init) == EXR_ERR_SUCCESS &&
                       exr_add_part(context, nullptr, EXR_STORAGE_SCANLINE, &part) == EXR_ERR_SUCCESS &&
                       exr_initialize_required_attr(context, part, &display, &data, 1.0f, &centre, 1.0f,
                                                    EXR_LINEORDER_INCREASING_Y,
                                                    compression == Imf::ZIP_COMPRESSION ? EXR_COMPRESSION_ZIP
                                                                                        : EXR_COMPRESSION_ZIPS) ==
                           EXR_ERR_SUCCESS;
        for (std::size_t c = 0; written && c < channels; ++c)
            written = exr_add_channel(context, part, image.channels[order[c]].c_str(), EXR_PIXEL_FLOAT,
                                      EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1) == EXR_ERR_SUCCESS;
        for (auto it = image.metadata.begin(); written && it != image.metadata.end(); ++it)
            written = exr_attr_set_string(context, part, it->first.c_str(), it->second.c_str()) == EXR_ERR_SUCCESS;
        written = written && exr_write_header(context) == EXR_ERR_SUCCESS;
        for (int k = 0; written && k < chunks; ++k)
            written = exr_write_scanline_chunk(context, part, w.ymin + k * lines, packed[static_cast<std::size_t>(k)].data(),
                                               packed[static_cast<std::size_t>(k)].size()) == EXR_ERR_SUCCESS;
        written = exr_finish(&context) == EXR_ERR_SUCCESS && written;
        context = nullptr;
        if (!written) {
            std::error_code ec;
            std::filesystem::remove(path, ec);
        }
        return written;
    } catch (...) {
        if (context) exr_finish(&context);
        std::error_code ec;
        std::filesystem::remove(path, ec);
        return false;
    }
}

}  // namespace cryptomatte::detail
