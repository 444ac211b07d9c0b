#include <cryptomatte/matte.h>

#include "exr_access.h"
#include "parallel.h"
#include "rank_reader.h"

#include <fmt/format.h>

#include <algorithm>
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

}  // namespace

FloatImage compute_mattes(const CryptomatteFile& file, const CryptomatteType& type,
                          const std::vector<IdSet>& sets, const MatteOptions& options,
                          const std::vector<std::string>& names) {
    if (!type.usable()) throw Error(file.path().string(), type.name(), type.problem);
    if (!names.empty() && names.size() != sets.size())
        throw Error(file.path().string(), type.name(),
                    fmt::format("{} channel names given for {} mattes", names.size(), sets.size()));

    const Box region = options.region.value_or(type.display_window);
    std::vector<std::string> channel_names = names;
    if (channel_names.empty())
        for (std::size_t c = 0; c < sets.size(); ++c) channel_names.push_back(fmt::format("matte{}", c));
    FloatImage image(region, type.display_window, std::move(channel_names));

    const Box active = region.intersect(type.data_window);
    const ChannelLookup lookup(sets);
    if (active.empty() || lookup.empty() || sets.empty()) return image;

    const int threads = detail::resolve_thread_count(options.threads);
    detail::use_exr_threads(threads);
    detail::RankReader reader(file, type);
    const std::size_t ranks = reader.rank_count();
    const int block = reader.preferred_block_rows();
    const std::size_t out_width = static_cast<std::size_t>(region.width());

    // Blocks aligned to the data window start, so EXR chunks are never split.
    for (int y0 = active.ymin; y0 <= active.ymax;) {
        const int chunk_end = type.data_window.ymin +
                              ((y0 - type.data_window.ymin) / block + 1) * block - 1;
        const int y1 = std::min(active.ymax, chunk_end);
        reader.read(y0, y1);
        detail::parallel_for(y0, y1 + 1, threads, [&](int from, int to) {
            for (int y = from; y < to; ++y) {
                const std::size_t out_row = static_cast<std::size_t>(y - region.ymin) * out_width;
                for (std::size_t r = 0; r < ranks; ++r) {
                    const float* ids = reader.ids(r, y) + (active.xmin - reader.xmin());
                    const float* coverage = reader.coverages(r, y) + (active.xmin - reader.xmin());
                    // Neighbouring pixels mostly share IDs: remember the last lookup.
                    Id last_id = 0;
                    ChannelLookup::Span last = lookup.find(0);
                    for (int x = 0; x < active.width(); ++x) {
                        const Id id = id_from_float(ids[x]);
                        if (id != last_id) {
                            last_id = id;
                            last = lookup.find(id);
                        }
                        if (last.count == 0) continue;
                        const std::size_t out = out_row + static_cast<std::size_t>(active.xmin - region.xmin + x);
                        for (std::uint32_t k = 0; k < last.count; ++k)
                            image.plane(lookup.channels()[last.begin + k])[out] += coverage[x];
                    }
                }
            }
        }, 8);
        y0 = y1 + 1;
    }

    if (options.clamp)
        for (float& v : image.pixels) v = std::clamp(v, 0.0f, 1.0f);
    return image;
}

FloatImage compute_matte(const CryptomatteFile& file, const CryptomatteType& type,
                         const IdSet& set, const MatteOptions& options) {
    return compute_mattes(file, type, {set}, options, {"A"});
}

}  // namespace cryptomatte
