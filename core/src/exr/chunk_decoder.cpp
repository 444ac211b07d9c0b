#include "exr/chunk_decoder.h"

#include "exr/compression.h"
#include "exr/core_context.h"
#include "exr/zip_seam.h"

#include <cryptomatte/parallel.h>

#include <openexr.h>
#include <libdeflate.h>
#include <Imath/half.h>

#include <fmt/format.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <string_view>

namespace cryptomatte::detail {

namespace {

// A part as the decoder needs it: where each wanted channel sits in a chunk's lines.
struct PartLayout {
    int index = 0;
    int xmin = 0, ymin = 0, ymax = 0;  // data window
    int width = 0;
    int lines_per_chunk = 1;
    exr_compression_t compression = EXR_COMPRESSION_NONE;
    std::uint64_t line_bytes = 0;  // all channels of one line
    const exr_attr_chlist_t* channels = nullptr;  // owned by the context
    struct Wanted {
        std::size_t plane = 0;          // index into the planes
        std::uint64_t byte_offset = 0;  // in a line
        int channel = 0;                // in the part's channel list
        bool half = false;              // 16-bit in the file, converted to float as OpenEXR does
    };
    std::vector<Wanted> wanted;
    // PIZ and RLE, and ZIP past the seam: OpenEXRCore's own decompression (its decode
    // pipeline), not core's libdeflate steps.
    bool use_core = false;
    bool core_decode() const noexcept { return use_core; }
};

// One worker's OpenEXRCore decode pipeline, kept across its chunks of one part (its buffers
// are reused), and the rows of a chunk that reaches past the rows asked for.
struct CoreScratch {
    exr_const_context_t context = nullptr;
    int part = -1;
    exr_decode_pipeline_t pipeline{};
    std::vector<float> rows;

    ~CoreScratch() { reset(); }
    void reset() noexcept {
        if (part >= 0) exr_decoding_destroy(context, &pipeline);
        part = -1;
        pipeline = exr_decode_pipeline_t{};
    }
};

// OpenEXR's ZIP predictor, undone in place: t[i] = t[i-1] + t[i] - 128, a running byte sum.
void undo_predictor(unsigned char* t, std::size_t n) noexcept {
    if (n == 0) return;
    std::size_t i = 1;
#if defined(__SSE2__)
    // The same sum sixteen bytes at a time: prefix sums within the vector by shifted adds,
    // plus the last byte so far broadcast to every lane.
    __m128i carry = _mm_set1_epi8(static_cast<char>(t[0]));
    const __m128i bias = _mm_set1_epi8(static_cast<char>(-128));
    for (; i + 16 <= n; i += 16) {
        __m128i x = _mm_add_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(t + i)), bias);
        x = _mm_add_epi8(x, _mm_slli_si128(x, 1));
        x = _mm_add_epi8(x, _mm_slli_si128(x, 2));
        x = _mm_add_epi8(x, _mm_slli_si128(x, 4));
        x = _mm_add_epi8(x, _mm_slli_si128(x, 8));
        x = _mm_add_epi8(x, carry);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(t + i), x);
        const __m128i high = _mm_unpackhi_epi8(x, x);
        carry = _mm_unpackhi_epi64(_mm_shufflehi_epi16(high, 0xFF), _mm_shufflehi_epi16(high, 0xFF));
    }
#endif
    for (; i < n; ++i) t[i] = static_cast<unsigned char>(t[i - 1] + t[i] - 128);
}

// After the predictor, byte j of the line data is t[j / 2] for even j and t[half + j / 2] for
// odd j. Writes `bytes` (even) bytes from line-data offset `at` (even) to `out`.
void interleave(const unsigned char* t, std::size_t half, std::size_t at, std::size_t bytes,
                unsigned char* out) noexcept {
    const unsigned char* even = t + at / 2;
    const unsigned char* odd = t + half + at / 2;
    const std::size_t pairs = bytes / 2;
    std::size_t k = 0;
#if defined(__SSE2__)
    for (; k + 16 <= pairs; k += 16) {
        const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(even + k));
        const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(odd + k));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * k), _mm_unpacklo_epi8(a, b));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * k + 16), _mm_unpackhi_epi8(a, b));
    }
#endif
    for (; k < pairs; ++k) {
        out[2 * k] = even[k];
        out[2 * k + 1] = odd[k];
    }
}

std::uint64_t sample_bytes(exr_pixel_type_t type) noexcept { return type == EXR_PIXEL_HALF ? 2 : 4; }

// `count` half floats (little-endian, as the file holds them) to floats, exactly.
void half_to_float(const unsigned char* in, std::size_t count, float* out) noexcept {
    for (std::size_t i = 0; i < count; ++i)
        out[i] = imath_half_to_float(static_cast<imath_half_bits_t>(in[2 * i] | (in[2 * i + 1] << 8)));
}

}  // namespace

// What one worker decodes with: kept by the decoder between reads, so a file read a block of
// rows at a time does not allocate an inflater and fault in fresh buffers for every block.
struct WorkerScratch {
    libdeflate_decompressor* inflater = libdeflate_alloc_decompressor();
    std::vector<unsigned char> packed, unpacked, halves;
    CoreScratch core;

    ~WorkerScratch() {
        if (inflater) libdeflate_free_decompressor(inflater);
    }
};

struct ChunkDecoder::Impl {
    std::shared_ptr<const CoreReadContext> core;  // the file's own, shared
    exr_const_context_t context = nullptr;
    std::vector<PartLayout> parts;
    Box window;
    int threads = 1;
    mutable std::mutex scratch_mutex;
    mutable std::vector<std::unique_ptr<WorkerScratch>> idle;  // one per worker, at most

    ~Impl() {
        idle.clear();  // their pipelines belong to the context
    }

    std::unique_ptr<WorkerScratch> take_scratch() const {
        {
            std::lock_guard lock(scratch_mutex);
            if (!idle.empty()) {
                auto scratch = std::move(idle.back());
                idle.pop_back();
                return scratch;
            }
        }
        return std::make_unique<WorkerScratch>();
    }
    void give_back(std::unique_ptr<WorkerScratch> scratch) const {
        std::lock_guard lock(scratch_mutex);
        idle.push_back(std::move(scratch));
    }

    // Decodes one chunk's rows that fall in [y0, y1], with the worker's scratch.
    bool decode_chunk(const PartLayout& part, int chunk_y, int y0, int y1, const std::vector<float*>& planes,
                      WorkerScratch& scratch) const noexcept {
        std::vector<unsigned char>& packed = scratch.packed;
        std::vector<unsigned char>& unpacked = scratch.unpacked;
        exr_chunk_info_t info;
        if (exr_read_scanline_chunk_info(context, part.index, chunk_y, &info) != EXR_ERR_SUCCESS) return false;
        const std::uint64_t lines = static_cast<std::uint64_t>(info.height);
        if (info.width != part.width || info.height <= 0 || info.start_y != chunk_y ||
            info.unpacked_size != lines * part.line_bytes || info.packed_size == 0)
            return false;
        if (part.core_decode()) return decode_with_core(part, info, y0, y1, planes, scratch.core);
        if (info.packed_size > info.unpacked_size) return false;
        try {
            packed.resize(info.packed_size);
        } catch (...) {
            return false;
        }
        if (exr_read_chunk(context, part.index, &info, packed.data()) != EXR_ERR_SUCCESS) return false;

        // As OpenEXR does, a chunk that would not compress is stored as it is.
        const unsigned char* lines_data = packed.data();
        const unsigned char* t = nullptr;
        std::size_t half = 0;
        if (part.compression != EXR_COMPRESSION_NONE && info.packed_size < info.unpacked_size) {
            try {
                unpacked.resize(info.unpacked_size);
            } catch (...) {
                return false;
            }
            std::size_t out = 0;
            if (libdeflate_zlib_decompress(scratch.inflater, packed.data(), info.packed_size, unpacked.data(),
                                           unpacked.size(), &out) != LIBDEFLATE_SUCCESS ||
                out != info.unpacked_size)
                return false;
            undo_predictor(unpacked.data(), unpacked.size());
            t = unpacked.data();
            half = (unpacked.size() + 1) / 2;
        } else if (info.packed_size != info.unpacked_size) {
            return false;
        }

        const std::size_t row_floats = static_cast<std::size_t>(window.width());
        const std::size_t column = static_cast<std::size_t>(part.xmin - window.xmin);
        const std::size_t bytes = static_cast<std::size_t>(part.width) * sizeof(float);
        const int from = std::max(y0, info.start_y);
        const int to = std::min(y1, info.start_y + info.height - 1);
        const std::size_t width = static_cast<std::size_t>(part.width);
        for (int y = from; y <= to; ++y) {
            const std::uint64_t line = static_cast<std::uint64_t>(y - info.start_y) * part.line_bytes;
            for (const PartLayout::Wanted& w : part.wanted) {
                float* plane_row = planes[w.plane] + static_cast<std::size_t>(y - y0) * row_floats + column;
                if (w.half) {
                    const unsigned char* in = lines_data + line + w.byte_offset;
                    if (t) {
                        try {
                            scratch.halves.resize(2 * width);
                        } catch (...) {
                            return false;
                        }
                        interleave(t, half, line + w.byte_offset, 2 * width, scratch.halves.data());
                        in = scratch.halves.data();
                    }
                    half_to_float(in, width, plane_row);
                    continue;
                }
                auto* out = reinterpret_cast<unsigned char*>(plane_row);
                if (t) interleave(t, half, line + w.byte_offset, bytes, out);
                else std::memcpy(out, lines_data + line + w.byte_offset, bytes);
            }
        }
        return true;
    }

    // A PIZ or RLE chunk through OpenEXRCore's decode pipeline, straight into the planes when
    // every line of the chunk is wanted, else through the worker's scratch rows.
    bool decode_with_core(const PartLayout& part, const exr_chunk_info_t& info, int y0, int y1,
                          const std::vector<float*>& planes, CoreScratch& core) const noexcept {
        try {
            if (core.part != part.index) {
                core.reset();
                core.context = context;
                if (exr_decoding_initialize(context, part.index, &info, &core.pipeline) != EXR_ERR_SUCCESS) {
                    exr_decoding_destroy(context, &core.pipeline);
                    core.pipeline = exr_decode_pipeline_t{};
                    return false;
                }
                core.part = part.index;
            } else if (exr_decoding_update(context, part.index, &info, &core.pipeline) != EXR_ERR_SUCCESS) {
                return false;
            }
            const int last = info.start_y + info.height - 1;
            const bool direct = info.start_y >= y0 && last <= y1;
            const std::size_t width = static_cast<std::size_t>(part.width);
            const std::size_t row_floats = static_cast<std::size_t>(window.width());
            const std::size_t column = static_cast<std::size_t>(part.xmin - window.xmin);
            if (!direct) core.rows.resize(part.wanted.size() * width * static_cast<std::size_t>(info.height));
            exr_decode_pipeline_t& pipe = core.pipeline;
            for (int c = 0; c < pipe.channel_count; ++c) {
                exr_coding_channel_info_t& channel = pipe.channels[c];
                channel.decode_to_ptr = nullptr;  // skipped unless wanted
                for (std::size_t w = 0; w < part.wanted.size(); ++w) {
                    if (part.wanted[w].channel != c) continue;
                    float* to = direct ? planes[part.wanted[w].plane] +
                                             static_cast<std::size_t>(info.start_y - y0) * row_floats + column
                                       : core.rows.data() + w * width * static_cast<std::size_t>(info.height);
                    channel.decode_to_ptr = reinterpret_cast<uint8_t*>(to);
                    channel.user_pixel_stride = sizeof(float);
                    channel.user_line_stride = static_cast<int32_t>((direct ? row_floats : width) * sizeof(float));
                    channel.user_bytes_per_element = sizeof(float);
                    channel.user_data_type = EXR_PIXEL_FLOAT;
                }
            }
            if (exr_decoding_choose_default_routines(context, part.index, &pipe) != EXR_ERR_SUCCESS ||
                exr_decoding_run(context, part.index, &pipe) != EXR_ERR_SUCCESS)
                return false;
            if (direct) return true;
            const int from = std::max(y0, info.start_y);
            const int to = std::min(y1, last);
            for (std::size_t w = 0; w < part.wanted.size(); ++w)
                for (int y = from; y <= to; ++y)
                    std::memcpy(planes[part.wanted[w].plane] + static_cast<std::size_t>(y - y0) * row_floats + column,
                                core.rows.data() + (w * static_cast<std::size_t>(info.height) +
                                                    static_cast<std::size_t>(y - info.start_y)) * width,
                                width * sizeof(float));
            return true;
        } catch (...) {
            return false;
        }
    }
};

bool chunk_decoder_enabled() noexcept {
    const char* choice = std::getenv("CRYPTOMATTE_DECODER");
    return !choice || std::string_view(choice) != "openexr";
}

ChunkDecoder::ChunkDecoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ChunkDecoder::~ChunkDecoder() = default;

ChunkDecoder::Opened ChunkDecoder::open(const CryptomatteFile& file, const std::vector<ChannelRef>& channels,
                                        const Box& window, int threads) {
    const auto decline = [](std::string code, std::string detail) {
        return Opened{nullptr, std::move(code), std::move(detail)};
    };
    if (!chunk_decoder_enabled()) return decline("turned-off", "CRYPTOMATTE_DECODER=openexr is set");
    if (channels.empty() || window.empty()) return decline("no-pixels", "nothing to read: no channel or an empty window");
    for (const ChannelRef& c : channels)
        if (c.type == ChannelType::UInt)
            return decline("not-float", fmt::format("channel {} is 32-bit unsigned; OpenEXR's reader converts it", c.name));

    auto impl = std::make_unique<Impl>();
    impl->window = window;
    impl->threads = thread_count(threads);  // 0: every core, as the API says
    impl->core = core_context(file);
    if (!impl->core)
        return decline("unreadable", "OpenEXRCore cannot read the header; OpenEXR's reader reads it or says why");
    impl->context = impl->core->get();

    std::map<int, PartLayout> parts;
    for (std::size_t plane = 0; plane < channels.size(); ++plane) {
        const ChannelRef& ref = channels[plane];
        auto [it, fresh] = parts.try_emplace(ref.part);
        PartLayout& part = it->second;
        if (fresh) {
            exr_storage_t storage;
            exr_compression_t compression;
            exr_attr_box2i_t dw;
            int32_t lines = 0;
            const exr_attr_chlist_t* list = nullptr;
            if (exr_get_storage(impl->context, ref.part, &storage) != EXR_ERR_SUCCESS)
                return decline("unreadable", fmt::format("OpenEXRCore cannot read part {}'s header", ref.part));
            if (storage != EXR_STORAGE_SCANLINE)
                return decline("not-scanline", fmt::format("part {} is {}; OpenEXR's reader reads it", ref.part,
                                                          storage == EXR_STORAGE_TILED ? "tiled" : "deep"));
            if (exr_get_compression(impl->context, ref.part, &compression) != EXR_ERR_SUCCESS ||
                exr_get_data_window(impl->context, ref.part, &dw) != EXR_ERR_SUCCESS ||
                exr_get_scanlines_per_chunk(impl->context, ref.part, &lines) != EXR_ERR_SUCCESS || lines <= 0 ||
                exr_get_channels(impl->context, ref.part, &list) != EXR_ERR_SUCCESS || !list)
                return decline("unreadable", fmt::format("OpenEXRCore cannot read part {}'s header", ref.part));
            if (compression != EXR_COMPRESSION_NONE && compression != EXR_COMPRESSION_ZIPS &&
                compression != EXR_COMPRESSION_ZIP && compression != EXR_COMPRESSION_PIZ &&
                compression != EXR_COMPRESSION_RLE)
                return decline("compression", fmt::format("part {} is {}-compressed; the chunk decoder reads none, rle, "
                                                          "zips, zip and piz",
                                                          ref.part, compression_name(static_cast<Imf::Compression>(compression))));
            part.index = ref.part;
            part.compression = compression;
            const bool zip = compression == EXR_COMPRESSION_ZIP || compression == EXR_COMPRESSION_ZIPS;
            part.use_core = compression == EXR_COMPRESSION_PIZ || compression == EXR_COMPRESSION_RLE ||
                            (zip && !hand_written_zip());
            part.xmin = dw.min.x;
            part.ymin = dw.min.y;
            part.ymax = dw.max.y;
            part.width = dw.max.x - dw.min.x + 1;
            part.lines_per_chunk = lines;
            part.channels = list;
            // The planes cover `window`: a part wider than it is OpenEXR's to read.
            if (part.width <= 0 || dw.min.x < window.xmin || dw.max.x > window.xmax)
                return decline("part-wider", fmt::format("part {}'s data window is wider than the type's", ref.part));
            // Lines hold every channel in header order; subsampled channels break that pattern.
            for (int c = 0; c < list->num_channels; ++c) {
                const exr_attr_chlist_entry_t& entry = list->entries[c];
                if (entry.x_sampling != 1 || entry.y_sampling != 1)
                    return decline("subsampled", fmt::format("part {} has subsampled channels", ref.part));
                part.line_bytes += sample_bytes(entry.pixel_type) * static_cast<std::uint64_t>(part.width);
            }
        }
        exr_result_t found = EXR_ERR_NO_ATTR_BY_NAME;
        std::uint64_t offset = 0;
        int index = 0;
        for (int c = 0; c < part.channels->num_channels; ++c) {
            const exr_attr_chlist_entry_t& entry = part.channels->entries[c];
            if (std::string_view(entry.name.str, static_cast<std::size_t>(entry.name.length)) == ref.name) {
                if (entry.pixel_type != EXR_PIXEL_FLOAT && entry.pixel_type != EXR_PIXEL_HALF)
                    return decline("not-float",
                                   fmt::format("channel {} is 32-bit unsigned; OpenEXR's reader converts it", ref.name));
                found = EXR_ERR_SUCCESS;
                index = c;
                break;
            }
            offset += sample_bytes(entry.pixel_type) * static_cast<std::uint64_t>(part.width);
        }
        if (found != EXR_ERR_SUCCESS)
            return decline("unreadable", fmt::format("OpenEXRCore does not list channel {}", ref.name));
        part.wanted.push_back({plane, offset, index, part.channels->entries[index].pixel_type == EXR_PIXEL_HALF});
    }
    for (auto& [index, part] : parts) impl->parts.push_back(std::move(part));
    return Opened{std::unique_ptr<ChunkDecoder>(new ChunkDecoder(std::move(impl))), {}, {}};
}

bool ChunkDecoder::covers_window() const noexcept {
    const Impl& impl = *impl_;
    for (const PartLayout& part : impl.parts)
        if (part.xmin != impl.window.xmin || part.width != impl.window.width() || part.ymin > impl.window.ymin ||
            part.ymax < impl.window.ymax)
            return false;
    return true;
}

bool ChunkDecoder::read(int y0, int y1, const std::vector<float*>& planes) noexcept {
    const Impl& impl = *impl_;
    struct Job {
        const PartLayout* part;
        int chunk_y;
    };
    std::vector<Job> jobs;
    try {
        for (const PartLayout& part : impl.parts) {
            const int from = std::max(y0, part.ymin);
            const int to = std::min(y1, part.ymax);
            if (from > to) continue;
            const int first = (from - part.ymin) / part.lines_per_chunk;
            const int last = (to - part.ymin) / part.lines_per_chunk;
            for (int k = first; k <= last; ++k) jobs.push_back({&part, part.ymin + k * part.lines_per_chunk});
        }
        std::atomic<bool> ok{true};
        parallel_for(0, static_cast<int>(jobs.size()), impl.threads, [&](int begin, int end) {
            std::unique_ptr<WorkerScratch> scratch = impl.take_scratch();
            if (!scratch->inflater) {
                ok = false;
                return;
            }
            for (int j = begin; j < end && ok.load(std::memory_order_relaxed); ++j)
                if (!impl.decode_chunk(*jobs[j].part, jobs[j].chunk_y, y0, y1, planes, *scratch))
                    ok = false;
            impl.give_back(std::move(scratch));
        }, 1);
        return ok;
    } catch (...) {
        return false;
    }
}

}  // namespace cryptomatte::detail
