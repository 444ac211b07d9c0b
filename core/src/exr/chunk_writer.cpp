#include "exr/chunk_writer.h"

#include "exr/chunk_compress.h"
#include "exr/compression.h"
#include "exr/core_context.h"
#include "exr/zip_seam.h"
#include "exr/exr_access.h"
#include <cryptomatte/error.h>

#include <cryptomatte/parallel.h>

#include <Imath/half.h>
#include <openexr.h>
#include <zlib.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <vector>

namespace cryptomatte::detail {

namespace {

static_assert(std::endian::native == std::endian::little, "EXR chunks are little-endian; so is this machine's memory");

// zlib's fastest level for the data of sparse chunks: on 1,000 mattes at 1080p, 0.13 s faster
// than level 6 for a file 4% larger.
constexpr int kSparseLevel = 1;
// Its memLevel: each literal ends in a full flush, which clears the hash table; at zlib's
// default (64 KiB cleared a flush) that was most of the writing of 1,000 mattes.
constexpr int kSparseMemory = 4;
// Literals shorter than this are tried as a fixed-Huffman block (FixedBlockWriter) first:
// zlib's cost is mostly per call, and a thousand mattes make 100,000 literals of 100 bytes.
constexpr std::size_t kFixedLiterals = 4096;
// Zeros between two boxes' rows that are assembled as data rather than left out.
constexpr std::size_t kJoinGap = 64;
// Runs of 128s are spliced in as made blocks: whole units of 2 KiB and 32 KiB (run_blocks),
// and what is left, 1 to 2047 bytes, as a block made for that length (remainder_blocks), so
// zlib deflates only the data bytes. Literals closer than kJoinLiterals are deflated as one.
constexpr std::size_t kRunUnit = 2048;
constexpr std::size_t kJoinLiterals = 32;
// Raw bytes of RLE, PIZ or uncompressed chunks packed before they are written.
constexpr std::size_t kBatchBytes = std::size_t{256} << 20;
// A chunk whose boxes hold more than this share of it is assembled whole.
constexpr std::size_t kDenseShare = 4;

// A raw deflate stream (no zlib header) that ends on a byte boundary and references nothing
// before itself, so it can be spliced between any two such pieces.
struct RunBlock {
    std::size_t size = 0;  // bytes of 128 it decodes to
    std::vector<unsigned char> deflated;
    uLong adler = 0;  // adler32 of those bytes
};

class RawDeflater {
public:
    // `memory`: zlib's memLevel (8, its default), which sizes the hash table every full flush clears.
    RawDeflater(int level, int strategy, int memory = 8) {
        if (deflateInit2(&stream_, level, Z_DEFLATED, -15, memory, strategy) != Z_OK)
            throw std::runtime_error("zlib cannot start");
    }
    ~RawDeflater() { deflateEnd(&stream_); }
    RawDeflater(const RawDeflater&) = delete;
    RawDeflater& operator=(const RawDeflater&) = delete;

    void reset() {
        if (deflateReset(&stream_) != Z_OK) throw std::runtime_error("zlib cannot restart");
    }
    // Deflates `size` bytes onto `out`, then flushes: Z_FULL_FLUSH ends on a byte boundary and
    // forgets the history, Z_FINISH ends the stream.
    void deflate_onto(const unsigned char* data, std::size_t size, int flush, std::vector<unsigned char>& out) {
        stream_.next_in = const_cast<unsigned char*>(data);
        stream_.avail_in = static_cast<uInt>(size);
        // The room is deflateBound's, so one call does it; a few more are allowed, no more.
        for (int attempt = 0; attempt < 8; ++attempt) {
            const std::size_t room = deflateBound(&stream_, stream_.avail_in) + 64;
            if (room > room_size_) {  // not zero-filled: deflate writes what is kept
                room_ = std::make_unique_for_overwrite<unsigned char[]>(room);
                room_size_ = room;
            }
            stream_.next_out = room_.get();
            stream_.avail_out = static_cast<uInt>(room);
            const int status = deflate(&stream_, flush);
            out.insert(out.end(), room_.get(), room_.get() + (room - stream_.avail_out));
            if (status == Z_STREAM_END) return;
            if (status != Z_OK) break;
            if (flush != Z_FINISH && stream_.avail_in == 0 && stream_.avail_out != 0) return;
        }
        throw std::runtime_error("zlib failed");
    }

private:
    z_stream stream_{};
    std::unique_ptr<unsigned char[]> room_;
    std::size_t room_size_ = 0;
};

// Runs of 1 to 15 times 2 KiB and 32 KiB, and 1 MiB, largest first: any run of whole
// units is a few of them, so few blocks (each a header and a flush) are spliced in.
const std::vector<RunBlock>& run_blocks() {
    static const std::vector<RunBlock> blocks = [] {
        std::vector<std::size_t> sizes = {std::size_t{1} << 20};
        for (std::size_t unit : {kRunUnit * 16, kRunUnit})
            for (std::size_t d = 15; d >= 1; --d) sizes.push_back(d * unit);
        const std::vector<unsigned char> run(sizes.front(), 128);
        std::vector<RunBlock> made;
        for (std::size_t size : sizes) {
            RunBlock& block = made.emplace_back();
            block.size = size;
            RawDeflater deflater(Z_BEST_COMPRESSION, Z_RLE);
            deflater.deflate_onto(run.data(), size, Z_FULL_FLUSH, block.deflated);
            block.adler = adler32_z(1, run.data(), size);
        }
        return made;
    }();
    return blocks;
}

// Runs of 1 to kRunUnit - 1 bytes of 128, index = length (0 is empty): what whole units leave.
const std::vector<RunBlock>& remainder_blocks() {
    static const std::vector<RunBlock> blocks = [] {
        const std::vector<unsigned char> run(kRunUnit, 128);
        std::vector<RunBlock> made(kRunUnit);
        RawDeflater deflater(Z_BEST_COMPRESSION, Z_RLE);
        for (std::size_t size = 1; size < kRunUnit; ++size) {
            RunBlock& block = made[size];
            block.size = size;
            deflater.reset();
            deflater.deflate_onto(run.data(), size, Z_FULL_FLUSH, block.deflated);
            block.adler = adler32_z(1, run.data(), size);
        }
        return made;
    }();
    return blocks;
}

// A row of one channel inside a chunk: where its bytes go, and its floats.
struct Piece {
    std::size_t offset = 0;
    const float* pixels = nullptr;
    std::size_t count = 0;
};

// A short literal as one fixed-Huffman deflate block (RFC 1951, 3.2.6), byte-aligned at both
// ends and referring to nothing before itself, so it can be spliced like the run blocks. Its
// matches are repeats at distance 1, 2 or 4 only: after ZIP's split and predictor, a matte's
// constant stretches are runs of one byte or of a pair. zlib costs some microseconds a call
// (trees built, a flush, a hash table cleared), and a thousand mattes make 100,000 literals
// of about 100 bytes; this costs a pass over the bytes.
class FixedBlockWriter {
public:
    explicit FixedBlockWriter(std::vector<unsigned char>& out) : out_(out) {}

    void write(const unsigned char* data, std::size_t n, bool final) {
        put(final ? 1 : 0, 1);
        put(1, 2);  // BTYPE 01: fixed codes
        for (std::size_t i = 0; i < n;) {
            std::size_t best = 0, distance = 0;
            for (std::size_t d : {1u, 2u, 4u}) {
                if (i < d) break;
                std::size_t length = 0;
                while (i + length < n && length < 258 && data[i + length] == data[i + length - d]) ++length;
                if (length > best) {
                    best = length;
                    distance = d;
                }
            }
            if (best >= 3) {
                put_length(best);
                put_code(static_cast<std::uint32_t>(distance == 4 ? 3 : distance - 1), 5);  // distance codes 0, 1, 3
                i += best;
            } else {
                put_literal(data[i++]);
            }
        }
        put_code(0, 7);  // end of block (256)
        if (final) {
            flush_bits();
            return;
        }
        // An empty stored block realigns the stream to a byte: 3 bits, padding, 00 00 ff ff.
        put(0, 3);
        flush_bits();
        static constexpr unsigned char kSync[4] = {0x00, 0x00, 0xff, 0xff};
        out_.insert(out_.end(), kSync, kSync + 4);
    }

private:
    // `count` bits of `bits`, least significant first (header fields and extra bits).
    void put(std::uint32_t bits, int count) {
        buffer_ |= static_cast<std::uint64_t>(bits) << filled_;
        filled_ += count;
        while (filled_ >= 8) {
            out_.push_back(static_cast<unsigned char>(buffer_));
            buffer_ >>= 8;
            filled_ -= 8;
        }
    }
    // A Huffman code of `length` bits, sent most significant first.
    void put_code(std::uint32_t code, int length) {
        std::uint32_t reversed = 0;
        for (int b = 0; b < length; ++b) reversed |= ((code >> b) & 1u) << (length - 1 - b);
        put(reversed, length);
    }
    void put_literal(unsigned char v) {
        if (v < 144) put_code(0x30u + v, 8);
        else put_code(0x190u + (v - 144u), 9);
    }
    void put_length(std::size_t length) {
        static constexpr std::uint16_t kBase[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                                    31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
        static constexpr std::uint8_t kExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                                    2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
        int k = 28;
        while (kBase[k] > length) --k;
        const std::uint32_t symbol = 257u + static_cast<std::uint32_t>(k);
        if (symbol < 280) put_code(symbol - 256u, 7);
        else put_code(0xc0u + (symbol - 280u), 8);
        if (kExtra[k]) put(static_cast<std::uint32_t>(length - kBase[k]), kExtra[k]);
    }
    void flush_bits() {
        if (filled_ > 0) out_.push_back(static_cast<unsigned char>(buffer_));
        buffer_ = 0;
        filled_ = 0;
    }

    std::vector<unsigned char>& out_;
    std::uint64_t buffer_ = 0;
    int filled_ = 0;
};

// A stored deflate block of `size` bytes (at most 65535), byte-aligned at both ends.
void append_stored(const unsigned char* data, std::size_t size, bool final, std::vector<unsigned char>& out) {
    const auto length = static_cast<std::uint16_t>(size);
    const auto complement = static_cast<std::uint16_t>(~length);
    const unsigned char header[5] = {static_cast<unsigned char>(final ? 1 : 0), static_cast<unsigned char>(length),
                                     static_cast<unsigned char>(length >> 8), static_cast<unsigned char>(complement),
                                     static_cast<unsigned char>(complement >> 8)};
    out.insert(out.end(), header, header + 5);
    out.insert(out.end(), data, data + size);
}

// `n` bytes in OpenEXR's RLE format (its rleCompress: runs of 3 or more as a count and a byte,
// the rest copied behind a negative count, at most 127 bytes a count).
void append_rle(const unsigned char* data, std::size_t n, std::vector<unsigned char>& out) {
    std::size_t i = 0;
    while (i < n) {
        std::size_t run = 1;
        while (i + run < n && data[i + run] == data[i] && run < 128) ++run;
        if (run >= 3) {
            out.push_back(static_cast<unsigned char>(run - 1));
            out.push_back(data[i]);
            i += run;
            continue;
        }
        // Copied bytes, up to the next run of three.
        std::size_t end = i;
        while (end < n && end - i < 127 && !(end + 2 < n && data[end] == data[end + 1] && data[end] == data[end + 2]))
            ++end;
        out.push_back(static_cast<unsigned char>(-static_cast<int>(end - i)));
        out.insert(out.end(), data + i, data + end);
        i = end;
    }
}

// The pieces of one box row, `count` floats written from raw offset `at`: its stretches of
// zeros of kSplitZeros floats or more (a box holds its matte's holes and the space around an
// L-shaped object) are left out, to be spliced in as runs; +0.0 only, -0.0 is data.
constexpr std::size_t kSplitZeros = 32;

void add_nonzero_pieces(const float* row, std::size_t count, std::size_t at, std::size_t bytes,
                        std::vector<Piece>& pieces) {
    const auto zero = [row](std::size_t i) { return std::bit_cast<std::uint32_t>(row[i]) == 0; };
    std::size_t i = 0;
    while (i < count) {
        while (i < count && zero(i)) ++i;
        if (i == count) return;
        const std::size_t begin = i;
        std::size_t end = i;  // one past the last non-zero float so far
        while (i < count) {
            if (!zero(i)) {
                end = ++i;
                continue;
            }
            std::size_t j = i;
            while (j < count && zero(j)) ++j;
            if (j - i >= kSplitZeros || j == count) {
                i = j;
                break;
            }
            i = j;
        }
        pieces.push_back({at + begin * bytes, row + begin, end - begin});
    }
}

// Packs chunks on one thread, keeping its buffers and compressors between them.
class ChunkPacker {
public:
    ChunkPacker(int bytes_per_pixel, Imf::Compression compression, exr_context_t context)
        : bytes_(bytes_per_pixel), compression_(compression), context_(context) {}

    std::vector<Piece> row_pieces;  // the caller's list of a chunk's pieces, kept for its allocation

    // `pieces` in increasing offset order, not overlapping; `size` the chunk's raw bytes, `y`
    // its first line in `part`.
    void pack(const std::vector<Piece>& pieces, std::size_t size, int part, int y, std::vector<unsigned char>& out) {
        if (compression_ == Imf::RLE_COMPRESSION) {
            join_segments(pieces);
            if (held_size_ * kDenseShare > size) {
                assemble(pieces, size, raw_);
                compress_with_openexr(part, y, size, out);
                return;
            }
            hold_segments(pieces);
            pack_sparse_rle(size, out);
            if (out.empty() || out.size() >= size) {  // stored as it is, as OpenEXR does
                assemble(pieces, size, raw_);
                out.assign(raw_.begin(), raw_.end());
            }
            return;
        }
        if (compression_ != Imf::ZIP_COMPRESSION && compression_ != Imf::ZIPS_COMPRESSION) {
            assemble(pieces, size, raw_);
            if (compression_ == Imf::NO_COMPRESSION) out.assign(raw_.begin(), raw_.end());
            else compress_with_openexr(part, y, size, out);
            return;
        }
        join_segments(pieces);
        if (held_size_ * kDenseShare > size || size < 2 * kRunUnit) {
            if (hand_written_zip()) pack_dense(pieces, size, out);
            else {  // past the seam (zip_seam.h): OpenEXRCore deflates it, as it does RLE and PIZ
                assemble(pieces, size, raw_);
                compress_with_openexr(part, y, size, out);
                return;
            }
        } else {
            hold_segments(pieces);
            pack_sparse(size, out);
        }
        if (out.empty() || out.size() >= size) {  // stored as it is, as OpenEXR does
            assemble(pieces, size, raw_);
            out.assign(raw_.begin(), raw_.end());
        }
    }

private:
    struct Segment {
        std::size_t begin = 0, end = 0;  // raw offsets
        std::size_t at = 0;              // where its bytes start in held_
    };
    // Bytes of the stream ZIP deflates (after the split, before the predictor) that come from
    // one segment: stream index i holds first[2 * (i - begin)].
    struct Mapped {
        std::size_t begin = 0, end = 0;
        const unsigned char* first = nullptr;
    };

    void put(const Piece& piece, unsigned char* to) const noexcept {
        if (bytes_ == 4) {
            std::memcpy(to, piece.pixels, piece.count * 4);
            return;
        }
        for (std::size_t i = 0; i < piece.count; ++i) {
            const unsigned short bits = half(piece.pixels[i]).bits();
            std::memcpy(to + 2 * i, &bits, 2);
        }
    }

    void assemble(const std::vector<Piece>& pieces, std::size_t size, std::vector<unsigned char>& raw) const {
        raw.assign(size, 0);
        for (const Piece& p : pieces) put(p, raw.data() + p.offset);
    }

    void join_segments(const std::vector<Piece>& pieces) {
        segments_.clear();
        for (const Piece& p : pieces) {
            const std::size_t end = p.offset + p.count * static_cast<std::size_t>(bytes_);
            if (!segments_.empty() && p.offset <= segments_.back().end + kJoinGap) segments_.back().end = end;
            else segments_.push_back({p.offset, end, 0});
        }
        std::size_t at = 0;
        for (Segment& s : segments_) {
            s.at = at;
            at += s.end - s.begin;
        }
        held_size_ = at;
    }

    // The segments' bytes, one after another, zeros between the pieces of one.
    void hold_segments(const std::vector<Piece>& pieces) {
        held_.assign(held_size_, 0);
        std::size_t s = 0;
        for (const Piece& p : pieces) {
            while (p.offset >= segments_[s].end) ++s;
            put(p, held_.data() + segments_[s].at + (p.offset - segments_[s].begin));
        }
    }

    void pack_dense(const std::vector<Piece>& pieces, std::size_t size, std::vector<unsigned char>& out) {
        assemble(pieces, size, raw_);
        prepared_.resize(size);
        split_and_predict(raw_.data(), size, prepared_.data());
        const std::size_t got = deflater_.deflate(prepared_.data(), size, deflated_);
        out.assign(deflated_.begin(), deflated_.begin() + static_cast<std::ptrdiff_t>(got));
    }

    // RLE and PIZ (and dense ZIP past the seam): OpenEXRCore's own compressor on the assembled
    // chunk, as its writer runs it.
    void compress_with_openexr(int part, int y, std::size_t size, std::vector<unsigned char>& out) {
        detail::compress_with_openexr(context_, part, y, raw_.data(), size, out);
    }

    // The sparse chunk as ZIP and RLE see it (split into even and odd bytes, then the predictor),
    // in order: literal(bytes, n, last) for each stretch holding data, run(n, last) for each
    // stretch of 128s (zeros) between. Only the literals' bytes are ever made.
    template <typename Literal, typename Run>
    void walk_sparse(std::size_t size, Literal&& literal, Run&& run) {
        const std::size_t half_size = (size + 1) / 2;
        // Where the segments' bytes land once split: the even bytes first, then the odd ones.
        mapped_.clear();
        for (const Segment& s : segments_) {
            const std::size_t b = (s.begin + 1) / 2, e = (s.end + 1) / 2;
            if (b < e) mapped_.push_back({b, e, held_.data() + s.at + (2 * b - s.begin)});
        }
        for (const Segment& s : segments_) {
            const std::size_t b = s.begin / 2, e = s.end / 2;
            if (b < e) mapped_.push_back({half_size + b, half_size + e, held_.data() + s.at + (2 * b + 1 - s.begin)});
        }
        // After the predictor, a stretch of zeros is 128s, except its first byte (which follows
        // data) and the stream's first byte (kept as it is): those and the data are literals.
        literals_.assign(1, {0, 1});
        for (const Mapped& m : mapped_) {
            const std::size_t b = m.begin, e = std::min(size, m.end + 1);
            if (b <= literals_.back().second + kJoinLiterals)
                literals_.back().second = std::max(literals_.back().second, e);
            else literals_.push_back({b, e});
        }
        std::size_t next_mapped = 0;
        for (std::size_t k = 0; k < literals_.size(); ++k) {
            const auto [b, e] = literals_[k];
            // Every gap between literals is a run of 128s.
            const std::size_t gap = (k + 1 < literals_.size() ? literals_[k + 1].first : size) - e;
            // The split bytes from b - 1 (0 before a literal) to e, then the predictor.
            values_.assign(e - b + 1, 0);
            for (; next_mapped < mapped_.size() && mapped_[next_mapped].begin < e; ++next_mapped) {
                const Mapped& m = mapped_[next_mapped];
                for (std::size_t i = m.begin; i < m.end; ++i) values_[i - b + 1] = m.first[2 * (i - m.begin)];
            }
            literal_.resize(e - b);
            for (std::size_t i = 0; i < e - b; ++i)
                literal_[i] = static_cast<unsigned char>(values_[i + 1] - values_[i] + 128);
            if (b == 0) literal_[0] = values_[1];
            const bool last = k + 1 == literals_.size();
            literal(literal_.data(), literal_.size(), last && gap == 0);
            if (gap > 0) run(gap, last);
        }
    }

    // ZIP: a zlib stream of the literals' blocks and the made blocks of 128s between.
    void pack_sparse(std::size_t size, std::vector<unsigned char>& out) {
        static constexpr unsigned char kZlibHeader[2] = {0x78, 0x01};  // deflate, 32 KiB window
        out.assign(kZlibHeader, kZlibHeader + 2);
        if (!text_) text_ = std::make_unique<RawDeflater>(kSparseLevel, Z_DEFAULT_STRATEGY, kSparseMemory);
        const std::vector<RunBlock>& blocks = run_blocks();
        const std::vector<RunBlock>& remainders = remainder_blocks();
        uLong adler = 1;
        const auto literal = [&](const unsigned char* data, std::size_t n, bool last) {
            adler = adler32_z(adler, data, n);
            // Short literals as a fixed-Huffman block, or stored where that would not shrink them
            // (noise); long ones through zlib, whose cost a call is then paid for.
            const std::size_t before = out.size();
            if (n >= kFixedLiterals) {
                text_->reset();
                text_->deflate_onto(data, n, last ? Z_FINISH : Z_FULL_FLUSH, out);
                return;
            }
            FixedBlockWriter(out).write(data, n, last);
            if (out.size() - before > n + 5) {
                out.resize(before);
                append_stored(data, n, last, out);
            }
        };
        const auto run = [&](std::size_t length, bool last) {
            for (std::size_t b = 0; length > 0;) {
                while (b < blocks.size() && blocks[b].size > length) ++b;
                const RunBlock& block = b < blocks.size() ? blocks[b] : remainders[length];
                out.insert(out.end(), block.deflated.begin(), block.deflated.end());
                adler = adler32_combine(adler, block.adler, static_cast<z_off_t>(block.size));
                length -= block.size;
            }
            if (last) FixedBlockWriter(out).write(nullptr, 0, true);
        };
        walk_sparse(size, literal, run);
        for (int shift : {24, 16, 8, 0}) out.push_back(static_cast<unsigned char>(adler >> shift));
    }

    // RLE (OpenEXR's rleCompress format: a count byte c >= 0 repeats the next byte c + 1 times,
    // c < 0 copies -c bytes): the literals run-length coded, the 128s between as pairs.
    void pack_sparse_rle(std::size_t size, std::vector<unsigned char>& out) {
        out.clear();
        const auto literal = [&](const unsigned char* data, std::size_t n, bool) { append_rle(data, n, out); };
        const auto run = [&](std::size_t length, bool) {
            static const std::vector<unsigned char> pairs = [] {
                std::vector<unsigned char> made;
                for (int i = 0; i < 1024; ++i) made.insert(made.end(), {127, 128});
                return made;
            }();
            for (; length >= 128 * 1024; length -= 128 * 1024) out.insert(out.end(), pairs.begin(), pairs.end());
            const std::size_t whole = length / 128;
            out.insert(out.end(), pairs.begin(), pairs.begin() + static_cast<std::ptrdiff_t>(2 * whole));
            if (length % 128) out.insert(out.end(), {static_cast<unsigned char>(length % 128 - 1), 128});
        };
        walk_sparse(size, literal, run);
    }

    const int bytes_;
    const Imf::Compression compression_;
    exr_context_t context_;
    ZipDeflater deflater_;
    std::unique_ptr<RawDeflater> text_;
    std::vector<Segment> segments_;
    std::vector<Mapped> mapped_;
    std::vector<std::pair<std::size_t, std::size_t>> literals_;
    std::size_t held_size_ = 0;
    std::vector<unsigned char> held_, raw_, prepared_, deflated_, values_, literal_;
};

}  // namespace

bool chunk_writer_enabled() noexcept {
    const char* choice = std::getenv("CRYPTOMATTE_WRITER");
    return !choice || std::string_view(choice) != "openexr";
}

ChunkWriteOutcome chunk_writer_declines(const Box& window, std::size_t channels, Imf::Compression compression,
                                        Imf::PixelType type) {
    if (!chunk_writer_enabled()) return {"turned-off", "CRYPTOMATTE_WRITER=openexr is set"};
    if (type != Imf::FLOAT && type != Imf::HALF)
        return {"pixel-type", "the chunk writer writes float and half channels; OpenEXR's writer writes the others"};
    if (is_lossy(compression) || lines_per_chunk(compression) == 0)
        return {"compression", "the chunk writer writes the lossless compressions (none, rle, zips, zip, piz)"};
    if (window.empty() || channels == 0) return {"no-pixels", "nothing to pack: no channel or an empty window"};
    const std::size_t line_bytes =
        channels * static_cast<std::size_t>(window.width()) * (type == Imf::FLOAT ? 4u : 2u);
    // EXR chunk sizes are 32-bit, and zlib takes 32-bit lengths.
    if (static_cast<std::size_t>(lines_per_chunk(compression)) * line_bytes >
        static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
        return {"chunk-over-2gib", "one chunk of these rows would hold over 2 GiB, more than EXR's chunk sizes"};
    return {};
}

namespace {

// One part as it is laid out in the file: channels in EXR's order, its line's bytes, its index.
struct WrittenPart {
    const PartPixels* part;
    std::vector<const ChannelPixels*> channels;
    std::size_t width = 0;
    std::size_t line_bytes = 0;
    int index = 0;
};

// One chunk of one part: the rows from y0.
struct WrittenChunk {
    const WrittenPart* layout;
    int y0;
};

// A multi-part file written chunk by chunk through OpenEXRCore: plan the layouts, write the
// header, then pack chunks in parallel and write them in file order. Past the plan nothing
// declines: a failure is an Error, and the file this write made is removed.
class PartChunkWrite {
public:
    PartChunkWrite(const std::filesystem::path& path, Imf::Compression compression, Imf::PixelType type)
        : path_(path), name_(path.string()), compression_(compression), bytes_(type == Imf::FLOAT ? 4 : 2),
          lines_(lines_per_chunk(compression)) {}
    PartChunkWrite(const PartChunkWrite&) = delete;
    PartChunkWrite& operator=(const PartChunkWrite&) = delete;
    ~PartChunkWrite() {
        if (context_) exr_finish(&context_);
    }

    // Each part's layout; the largest chunk's bytes and whether names need EXR's long-name flag.
    void plan(const std::vector<PartPixels>& given) {
        for (const PartPixels& p : given) {
            WrittenPart& layout = parts_.emplace_back();
            layout.part = &p;
            // EXR lines hold the channels in name order (strcmp's, as OpenEXR sorts them).
            for (const ChannelPixels& c : p.channels) layout.channels.push_back(&c);
            std::sort(layout.channels.begin(), layout.channels.end(), [](const ChannelPixels* a, const ChannelPixels* b) {
                return std::strcmp(a->name.c_str(), b->name.c_str()) < 0;
            });
            for (std::size_t i = 1; i < layout.channels.size(); ++i)
                if (layout.channels[i]->name == layout.channels[i - 1]->name)
                    throw Error(name_, {}, fmt::format("two channels are named {}", layout.channels[i]->name));
            layout.width = static_cast<std::size_t>(p.window.width());
            layout.line_bytes = p.channels.size() * layout.width * static_cast<std::size_t>(bytes_);
            largest_chunk_ = std::max(largest_chunk_, static_cast<std::size_t>(lines_) * layout.line_bytes);
            // Names over 31 bytes (real manifest names are) need EXR's long-name flag; over 255,
            // the callers refuse them before any work (check_exr_name).
            long_names_ |= p.name.size() > kShortExrName;
            for (const ChannelPixels* c : layout.channels) long_names_ |= c->name.size() > kShortExrName;
            if (p.metadata)
                for (const auto& [key, value] : *p.metadata) long_names_ |= key.size() > kShortExrName;
        }
        for (const WrittenPart& layout : parts_)
            for (int y0 = layout.part->window.ymin; y0 <= layout.part->window.ymax; y0 += lines_)
                jobs_.push_back({&layout, y0});
    }

    // The header first: OpenEXRCore's compressors work on a context that is writing data. Core's
    // messages are kept for the Error a failed write throws (compressors may fail on any worker
    // thread).
    void write_header(const Box& display_window, Imf::PixelType type) {
        exr_context_initializer_t init = core_initializer(&messages_);
        const Box& d = display_window.empty() ? parts_.front().part->window : display_window;
        const exr_attr_box2i_t display{{d.xmin, d.ymin}, {d.xmax, d.ymax}};
        const exr_attr_v2f_t centre{0.0f, 0.0f};
        created_ = exr_start_write(&context_, name_.c_str(), EXR_WRITE_FILE_DIRECTLY, &init) == EXR_ERR_SUCCESS;
        if (!created_) fail("opening");
        bool written = !long_names_ || exr_set_longname_support(context_, 1) == EXR_ERR_SUCCESS;
        for (WrittenPart& layout : parts_) {
            const PartPixels& p = *layout.part;
            const exr_attr_box2i_t data{{p.window.xmin, p.window.ymin}, {p.window.xmax, p.window.ymax}};
            written = written &&
                      exr_add_part(context_, p.name.empty() ? nullptr : p.name.c_str(), EXR_STORAGE_SCANLINE,
                                   &layout.index) == EXR_ERR_SUCCESS &&
                      exr_initialize_required_attr(context_, layout.index, &display, &data, 1.0f, &centre, 1.0f,
                                                   EXR_LINEORDER_INCREASING_Y, core_compression(compression_)) ==
                          EXR_ERR_SUCCESS;
            for (std::size_t c = 0; written && c < layout.channels.size(); ++c)
                written = exr_add_channel(context_, layout.index, layout.channels[c]->name.c_str(),
                                          type == Imf::FLOAT ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF,
                                          EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1) == EXR_ERR_SUCCESS;
            if (p.metadata)
                for (auto it = p.metadata->begin(); written && it != p.metadata->end(); ++it)
                    written = set_by_the_writer(it->first) ||
                              exr_attr_set_string(context_, layout.index, it->first.c_str(), it->second.c_str()) ==
                                  EXR_ERR_SUCCESS;
        }
        if (!written || exr_write_header(context_) != EXR_ERR_SUCCESS) fail("the header");
    }

    // Every chunk, packed in parallel a batch at a time and written in file order. A batch holds
    // about kBatchBytes of raw chunks, or 16 times that in ZIP, whose packed chunks of mattes are
    // a small part of their raw bytes; and at least a chunk per thread.
    void write_chunks(int threads, std::size_t batch_bytes) {
        const int chunks = static_cast<int>(jobs_.size());
        const bool zip = compression_ == Imf::ZIP_COMPRESSION || compression_ == Imf::ZIPS_COMPRESSION;
        if (batch_bytes == 0) batch_bytes = (zip ? 16 : 1) * kBatchBytes;
        const auto workers = static_cast<std::size_t>(thread_count(threads));
        const std::size_t per_batch = std::max(workers, batch_bytes / largest_chunk_);
        const int batch = static_cast<int>(std::min<std::size_t>(per_batch, static_cast<std::size_t>(chunks)));
        std::vector<std::unique_ptr<ChunkPacker>> packers(workers);
        std::vector<std::vector<unsigned char>> packed(static_cast<std::size_t>(batch));
        for (int first = 0; first < chunks; first += batch) {
            const int last = std::min(chunks, first + batch);
            parallel_chunks(first, last, 1, threads, [&](int from, int to, int slot) {
                std::unique_ptr<ChunkPacker>& packer = packers[static_cast<std::size_t>(slot)];
                if (!packer) packer = std::make_unique<ChunkPacker>(bytes_, compression_, context_);
                for (int k = from; k < to; ++k)
                    pack(jobs_[static_cast<std::size_t>(k)], *packer, packed[static_cast<std::size_t>(k - first)]);
            });
            for (int k = first; k < last; ++k) {
                std::vector<unsigned char>& chunk = packed[static_cast<std::size_t>(k - first)];
                const WrittenChunk& job = jobs_[static_cast<std::size_t>(k)];
                if (exr_write_scanline_chunk(context_, job.layout->index, job.y0, chunk.data(), chunk.size()) !=
                    EXR_ERR_SUCCESS)
                    fail("a chunk");
                std::vector<unsigned char>().swap(chunk);
            }
        }
    }

    void finish() {
        const exr_result_t result = exr_finish(&context_);
        context_ = nullptr;
        if (result != EXR_ERR_SUCCESS) fail("closing");
    }

    // Ends the write as failed at `step`: the context closed, the file removed, the Error thrown.
    [[noreturn]] void fail(std::string_view step) {
        std::string reason;
        {
            const std::lock_guard lock(messages_.mutex);
            reason = messages_.first.empty() ? std::string("OpenEXRCore failed") : messages_.first;
        }
        abandon();
        throw Error(name_, {}, fmt::format("cannot write ({}): {}", step, reason));
    }

    // The context closed and the file this write made removed.
    void abandon() noexcept {
        if (context_) exr_finish(&context_);
        context_ = nullptr;
        std::error_code ec;
        if (created_) std::filesystem::remove(path_, ec);
        created_ = false;
    }

    const std::string& name() const noexcept { return name_; }

private:
    // The non-zero pieces of one chunk's rows, packed by `packer` into `out`.
    void pack(const WrittenChunk& job, ChunkPacker& packer, std::vector<unsigned char>& out) const {
        const WrittenPart& layout = *job.layout;
        const Box& w = layout.part->window;
        const int n = std::min(lines_, w.ymax - job.y0 + 1);
        std::vector<Piece>& pieces = packer.row_pieces;
        pieces.clear();
        for (int l = 0; l < n; ++l)
            for (std::size_t c = 0; c < layout.channels.size(); ++c) {
                const ChannelPixels& ch = *layout.channels[c];
                const int y = job.y0 + l;
                const int x0 = std::max(ch.box.xmin, w.xmin), x1 = std::min(ch.box.xmax, w.xmax);
                if (ch.box.empty() || y < ch.box.ymin || y > ch.box.ymax || x0 > x1) continue;
                const float* row = ch.pixels + static_cast<std::size_t>(y - ch.box.ymin) * ch.stride +
                                   static_cast<std::size_t>(x0 - ch.box.xmin);
                const std::size_t at =
                    static_cast<std::size_t>(l) * layout.line_bytes +
                    (c * layout.width + static_cast<std::size_t>(x0 - w.xmin)) * static_cast<std::size_t>(bytes_);
                add_nonzero_pieces(row, static_cast<std::size_t>(x1 - x0 + 1), at, static_cast<std::size_t>(bytes_),
                                   pieces);
            }
        packer.pack(pieces, static_cast<std::size_t>(n) * layout.line_bytes, layout.index, job.y0, out);
    }

    const std::filesystem::path path_;
    const std::string name_;
    const Imf::Compression compression_;
    const int bytes_;
    const int lines_;
    CoreMessages messages_;
    exr_context_t context_ = nullptr;
    bool created_ = false;  // only a file this write made is removed
    std::vector<WrittenPart> parts_;
    std::vector<WrittenChunk> jobs_;
    std::size_t largest_chunk_ = 1;
    bool long_names_ = false;
};

}  // namespace

ChunkWriteOutcome write_exr_part_chunks(const std::filesystem::path& path, const Box& display_window,
                                        const std::vector<PartPixels>& given, Imf::Compression compression,
                                        Imf::PixelType type, int threads, std::size_t batch_bytes) {
    if (given.empty()) return {"no-pixels", "nothing to pack: no part"};
    for (const PartPixels& p : given)
        if (ChunkWriteOutcome declined = chunk_writer_declines(p.window, p.channels.size(), compression, type);
            !declined.written())
            return declined;
    PartChunkWrite write(path, compression, type);
    try {
        write.plan(given);
        write.write_header(display_window, type);
        write.write_chunks(threads, batch_bytes);
        write.finish();
        return {};
    } catch (const Error&) {
        write.abandon();
        throw;
    } catch (const std::exception& e) {
        write.abandon();
        throw Error(write.name(), {}, fmt::format("cannot write: {}", e.what()));
    }
}

ChunkWriteOutcome write_exr_chunks(const std::filesystem::path& path, const Box& window, const Box& display_window,
                                   const std::vector<ChannelPixels>& channels,
                                   const std::map<std::string, std::string>& metadata, Imf::Compression compression,
                                   Imf::PixelType type, int threads, std::size_t batch_bytes) {
    return write_exr_part_chunks(path, display_window, {PartPixels{{}, window, channels, &metadata}}, compression,
                                 type, threads, batch_bytes);
}

ChunkWriteOutcome write_exr_chunks(const std::filesystem::path& path, const FloatImage& image,
                                   Imf::Compression compression, Imf::PixelType type, int threads) {
    std::vector<ChannelPixels> channels;
    for (std::size_t c = 0; c < image.channels.size(); ++c)
        channels.push_back({image.channels[c], image.window, image.plane(c), static_cast<std::size_t>(image.window.width())});
    return write_exr_chunks(path, image.window, image.display_window, channels, image.metadata, compression, type,
                            threads);
}

}  // namespace cryptomatte::detail
