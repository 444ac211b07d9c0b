#include <cryptomatte/matte.h>

#include "exr/exr_access.h"
#include "type_name.h"
#include <cryptomatte/parallel.h>
#include "huge_pages.h"
#include "exr/rank_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <mutex>
#include <span>
#include <unordered_map>

namespace cryptomatte {

namespace {

// ID -> the output channels whose set holds it, flattened so the hot loop does one
// hash lookup per rank sample.
class ChannelLookup {
public:
    explicit ChannelLookup(const std::vector<IdSet>& sets) {
        std::unordered_map<Id, std::vector<std::uint32_t>> lists;
        for (std::size_t c = 0; c < sets.size(); ++c)
            for (Id id : sets[c]) lists[id].push_back(static_cast<std::uint32_t>(c));
        spans_.reserve(lists.size());
        for (auto& [id, channels] : lists) {
            spans_.emplace(id, Span{static_cast<std::uint32_t>(flat_.size()),
                                    static_cast<std::uint32_t>(channels.size())});
            flat_.insert(flat_.end(), channels.begin(), channels.end());
        }
    }

    struct Span {
        std::uint32_t begin = 0;
        std::uint32_t count = 0;
    };

    Span find(Id id) const {
        const auto it = spans_.find(id);
        return it == spans_.end() ? Span{} : it->second;
    }
    const std::uint32_t* channels() const noexcept { return flat_.data(); }
    bool empty() const noexcept { return spans_.empty(); }

private:
    std::unordered_map<Id, Span> spans_;
    std::vector<std::uint32_t> flat_;
};

// Adds the coverage of selected IDs in one row segment of one rank to the output planes.
// When given, marks the rows it touched: dirty[channel * dirty_stride] for this row.
void accumulate(const ChannelLookup& lookup, const float* ids, const float* coverage, int count,
                FloatImage& image, std::size_t out, unsigned char* dirty = nullptr,
                std::size_t dirty_stride = 0) {
    const auto mark = [&](const ChannelLookup::Span& span) {
        if (dirty)
            for (std::uint32_t k = 0; k < span.count; ++k) dirty[lookup.channels()[span.begin + k] * dirty_stride] = 1;
    };
    // Neighbouring pixels mostly share IDs: remember the last lookup.
    Id last_id = 0;
    ChannelLookup::Span last = lookup.find(0);
    if (count > 0) mark(last);
    for (int x = 0; x < count; ++x) {
        const Id id = id_from_float(ids[x]);
        if (id != last_id) {
            last_id = id;
            last = lookup.find(id);
            mark(last);
        }
        for (std::uint32_t k = 0; k < last.count; ++k)
            image.plane(lookup.channels()[last.begin + k])[out + static_cast<std::size_t>(x)] += coverage[x];
    }
}

// Calls visit(x, channel) for every sample of a row segment that has coverage and whose ID a
// set holds, in order: what the cropped mattes' two passes walk.
template <typename Visit>
void for_each_covered(const ChannelLookup& lookup, const float* ids, const float* coverage, int count, Visit&& visit) {
    Id last_id = 0;
    ChannelLookup::Span last = lookup.find(0);
    for (int x = 0; x < count; ++x) {
        if (coverage[x] == 0.0f) continue;  // adds nothing, and may lie outside every box
        const Id id = id_from_float(ids[x]);
        if (id != last_id) {
            last_id = id;
            last = lookup.find(id);
        }
        for (std::uint32_t k = 0; k < last.count; ++k) visit(x, lookup.channels()[last.begin + k]);
    }
}

FloatImage blank_mattes(const Box& region, const Box& display_window, std::size_t count,
                        const std::vector<std::string>& names) {
    std::vector<std::string> channel_names = names;
    if (channel_names.empty())
        for (std::size_t c = 0; c < count; ++c) channel_names.push_back(fmt::format("matte{}", c));
    return FloatImage(region, display_window, std::move(channel_names));
}

void finish(FloatImage& image, const MatteOptions& options) {
    if (options.clamp)
        for (float& v : image.pixels) v = std::clamp(v, 0.0f, 1.0f);
}

// Calls row(y) for every row of `active`, over the threads.
template <typename Row>
void for_rows(int y0, int y1, int threads, Row&& row) {
    parallel_for(y0, y1 + 1, threads, [&](int from, int to) {
        for (int y = from; y < to; ++y) row(y);
    }, 8);
}

}  // namespace

void stream_mattes(const CryptomatteFile& file, const CryptomatteType& type,
                   const std::vector<IdSet>& sets, const MatteOptions& options,
                   const std::vector<std::string>& names,
                   const std::function<void(const FloatImage& block)>& consume,
                   const std::optional<Box>& requested, int threads_asked) {
    require_usable(file, type);
    if (!names.empty() && names.size() != sets.size())
        throw Error(file.path().string(), type.name(),
                    fmt::format("{} channel names given for {} mattes", names.size(), sets.size()));
    const Box region = requested.value_or(type.display_window);
    if (region.empty()) return;
    const Box active = region.intersect(type.data_window);
    const ChannelLookup lookup(sets);
    const int threads = thread_count(threads_asked);
    constexpr int kBlockRows = 64;

    // One block buffer for the whole pass. Only the rows the last block touched are
    // cleared: with hundreds of mattes most rows of most planes stay zero, and clearing them
    // all would cost more than the decoding. dirty[channel * kDirtyStride + row]; blocks of
    // DWAB files are 256 rows.
    constexpr std::size_t kDirtyStride = 256;
    FloatImage block = blank_mattes({region.xmin, 0, region.xmax, -1}, type.display_window, sets.size(), names);
    block.window.ymax = kBlockRows - 1;
    detail::reserve_in_huge_pages(block.pixels, block.plane_size() * sets.size());
    block.pixels.resize(block.plane_size() * sets.size());
    std::vector<unsigned char> dirty(sets.size() * kDirtyStride, 0);
    const std::size_t row_floats = static_cast<std::size_t>(region.width());
    const auto start_block = [&](int y0, int y1) {
        // Clear what the last block touched, in its own geometry: the buffer is then all
        // zeros, so a block of another height (the last one) only needs resizing.
        const std::size_t rows = std::min<std::size_t>(static_cast<std::size_t>(block.window.height()), kDirtyStride);
        for (std::size_t c = 0; c < sets.size(); ++c)
            for (std::size_t row = 0; row < rows; ++row)
                if (unsigned char& d = dirty[c * kDirtyStride + row]) {
                    std::fill_n(block.plane(c) + row * row_floats, row_floats, 0.0f);
                    d = 0;
                }
        block.window.ymin = y0;
        block.window.ymax = y1;
        block.pixels.resize(block.plane_size() * sets.size());
    };
    // Rows of the region above and below the data window (or all, when nothing is
    // selected) are zeros: no need to decode anything for them.
    const auto emit_zeros = [&](int y0, int y1) {
        for (int y = y0; y <= y1; y += kBlockRows) {
            start_block(y, std::min(y1, y + kBlockRows - 1));
            consume(block);
        }
    };
    if (active.empty() || lookup.empty()) {
        emit_zeros(region.ymin, region.ymax);
        return;
    }
    emit_zeros(region.ymin, active.ymin - 1);

    detail::RankReader reader(file, type, threads);
    const int column = active.xmin - reader.xmin();
    reader.for_each_block(active.ymin, active.ymax, [&](int y0, int y1) {
        start_block(y0, y1);
        for_rows(y0, y1, threads, [&](int y) {
            const std::size_t out = block.index(active.xmin, y);
            unsigned char* row_dirty = dirty.data() + (y - y0);
            for (std::size_t r = 0; r < reader.rank_count(); ++r)
                accumulate(lookup, reader.ids(r, y) + column, reader.coverages(r, y) + column,
                           active.width(), block, out, row_dirty, kDirtyStride);
        });
        if (options.clamp)
            for (std::size_t c = 0; c < sets.size(); ++c)
                for (int row = 0; row <= y1 - y0; ++row)
                    if (dirty[c * kDirtyStride + static_cast<std::size_t>(row)])
                        for (float& v : std::span(block.plane(c) + static_cast<std::size_t>(row) * row_floats, row_floats))
                            v = std::clamp(v, 0.0f, 1.0f);
        consume(block);
    });
    emit_zeros(active.ymax + 1, region.ymax);
}

FloatImage compute_mattes(const CryptomatteFile& file, const CryptomatteType& type,
                          const std::vector<IdSet>& sets, const MatteOptions& options,
                          const std::vector<std::string>& names, const std::optional<Box>& requested,
                          int threads) {
    require_usable(file, type);
    const Box region = requested.value_or(type.display_window);
    FloatImage image = blank_mattes(region, type.display_window, sets.size(), names);
    stream_mattes(file, type, sets, options, names, [&](const FloatImage& block) {
        for (std::size_t c = 0; c < block.channels.size(); ++c)
            std::copy_n(block.plane(c), block.plane_size(), image.plane(c) + image.index(region.xmin, block.window.ymin));
    }, region, threads);
    return image;
}

std::vector<Box> matte_boxes(const CryptomatteFile& file, const CryptomatteType& type, const std::vector<IdSet>& sets,
                             const std::optional<Box>& requested, int threads_asked) {
    require_usable(file, type);
    std::vector<Box> boxes(sets.size());
    const Box active = requested.value_or(type.display_window).intersect(type.data_window);
    const ChannelLookup lookup(sets);
    if (active.empty() || lookup.empty()) return boxes;
    const int threads = thread_count(threads_asked);
    detail::RankReader reader(file, type, threads);
    const int column = active.xmin - reader.xmin();
    // Each set's box, from every sample with coverage.
    std::mutex merging;
    reader.for_each_block(active.ymin, active.ymax, [&](int y0, int y1) {
        parallel_for(y0, y1 + 1, threads, [&](int from, int to) {
            std::vector<Box> local(sets.size());
            for (int y = from; y < to; ++y)
                for (std::size_t r = 0; r < reader.rank_count(); ++r)
                    for_each_covered(lookup, reader.ids(r, y) + column, reader.coverages(r, y) + column,
                                     active.width(), [&](int x, std::uint32_t c) {
                                         Box& b = local[c];
                                         const int px = active.xmin + x;
                                         b = b.empty() ? Box{px, y, px, y}
                                                       : Box{std::min(b.xmin, px), std::min(b.ymin, y),
                                                             std::max(b.xmax, px), std::max(b.ymax, y)};
                                     });
            std::lock_guard lock(merging);
            for (std::size_t c = 0; c < sets.size(); ++c) boxes[c] = boxes[c].united(local[c]);
        }, 8);
    });
    return boxes;
}

std::vector<FloatImage> compute_cropped_mattes(const CryptomatteFile& file, const CryptomatteType& type,
                                               const std::vector<IdSet>& sets, const MatteOptions& options,
                                               const std::vector<std::string>& names,
                                               const std::optional<Box>& region, int threads) {
    return compute_cropped_mattes(file, type, sets, matte_boxes(file, type, sets, region, threads), options, names,
                                  region, threads);
}

std::vector<FloatImage> compute_cropped_mattes(const CryptomatteFile& file, const CryptomatteType& type,
                                               const std::vector<IdSet>& sets, const std::vector<Box>& boxes,
                                               const MatteOptions& options, const std::vector<std::string>& names,
                                               const std::optional<Box>& requested, int threads_asked) {
    require_usable(file, type);
    if (!names.empty() && names.size() != sets.size())
        throw Error(file.path().string(), type.name(),
                    fmt::format("{} channel names given for {} mattes", names.size(), sets.size()));
    if (boxes.size() != sets.size())
        throw Error(file.path().string(), type.name(),
                    fmt::format("{} boxes given for {} mattes", boxes.size(), sets.size()));
    std::vector<FloatImage> mattes(sets.size());
    for (std::size_t c = 0; c < sets.size(); ++c) {
        mattes[c].display_window = type.display_window;
        mattes[c].channels = {names.empty() ? fmt::format("matte{}", c) : names[c]};
    }
    const Box region = requested.value_or(type.display_window);
    const Box active = region.intersect(type.data_window);
    const ChannelLookup lookup(sets);
    if (active.empty() || lookup.empty()) return mattes;

    // The pixels of the rows any box holds, each sample added where it falls, in rank order as
    // compute_mattes adds them (so the sums are the same, bit for bit).
    Box rows;
    for (std::size_t c = 0; c < sets.size(); ++c) {
        const Box box = boxes[c].intersect(active);
        if (box.empty()) continue;
        mattes[c] = FloatImage(box, type.display_window, mattes[c].channels);
        rows = rows.united(box);
    }
    if (rows.empty()) return mattes;
    const int threads = thread_count(threads_asked);
    detail::RankReader reader(file, type, threads);
    const int column = active.xmin - reader.xmin();
    reader.for_each_block(rows.ymin, rows.ymax, [&](int y0, int y1) {
        for_rows(y0, y1, threads, [&](int y) {
            for (std::size_t r = 0; r < reader.rank_count(); ++r) {
                const float* coverage = reader.coverages(r, y) + column;
                for_each_covered(lookup, reader.ids(r, y) + column, coverage, active.width(),
                                 [&](int x, std::uint32_t c) {
                                     FloatImage& matte = mattes[c];
                                     const int px = active.xmin + x;
                                     if (matte.window.contains(px, y)) matte.plane(0)[matte.index(px, y)] += coverage[x];
                                 });
            }
        });
    });
    for (FloatImage& matte : mattes) finish(matte, options);
    return mattes;
}

FloatImage compute_mattes(const RankImage& ranks, const std::vector<IdSet>& sets,
                          const MatteOptions& options, const std::vector<std::string>& names,
                          const std::optional<Box>& requested, int threads) {
    if (!names.empty() && names.size() != sets.size())
        throw Error(fmt::format("{} channel names given for {} mattes", names.size(), sets.size()));
    const Box region = requested.value_or(ranks.display_window());
    FloatImage image = blank_mattes(region, ranks.display_window(), sets.size(), names);
    const Box active = region.intersect(ranks.window());
    const ChannelLookup lookup(sets);
    if (active.empty() || lookup.empty()) return image;

    for_rows(active.ymin, active.ymax, thread_count(threads), [&](int y) {
        const std::size_t out = image.index(active.xmin, y);
        const std::size_t in = ranks.index(active.xmin, y);
        for (std::size_t r = 0; r < ranks.rank_count(); ++r)
            accumulate(lookup, ranks.ids(r) + in, ranks.coverages(r) + in, active.width(), image, out);
    });
    finish(image, options);
    return image;
}

FloatImage compute_matte(const CryptomatteFile& file, const CryptomatteType& type, const IdSet& set,
                         const MatteOptions& options, const std::optional<Box>& region, int threads) {
    return compute_mattes(file, type, {set}, options, {"A"}, region, threads);
}

}  // namespace cryptomatte
