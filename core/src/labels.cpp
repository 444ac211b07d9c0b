#include <cryptomatte/labels.h>

#include <cryptomatte/parallel.h>
#include "exr/rank_reader.h"
#include "type_name.h"

#include <algorithm>
#include <unordered_map>
#include <utility>

namespace cryptomatte {

namespace {

struct Winner {
    Id id = kBackgroundId;
    float coverage = 0.0f;
};

Winner dominant(const float* ids, const float* coverages, std::size_t count, std::size_t stride) noexcept {
    // Pixels hold a handful of ranks: a linear merge beats any map.
    constexpr std::size_t kInline = 32;
    Winner inline_samples[kInline];
    std::vector<Winner> spilled;
    Winner* samples = inline_samples;
    if (count > kInline) {
        spilled.resize(count);
        samples = spilled.data();
    }
    std::size_t distinct = 0;
    float total = 0.0f;
    for (std::size_t r = 0; r < count; ++r) {
        const Id id = id_from_float(ids[r * stride]);
        const float coverage = coverages[r * stride];
        if (id == kBackgroundId || coverage == 0.0f) continue;
        total += coverage;
        std::size_t k = 0;
        while (k < distinct && samples[k].id != id) ++k;
        if (k == distinct) samples[distinct++] = {id, 0.0f};
        samples[k].coverage += coverage;
    }
    Winner best{kBackgroundId, 1.0f - total};
    for (std::size_t k = 0; k < distinct; ++k)
        if (samples[k].coverage > best.coverage || (samples[k].coverage == best.coverage && samples[k].id < best.id))
            best = samples[k];
    return best;
}

// Every pixel's winner over `window`, before numbering; kBackgroundId where nothing selected wins.
struct Winners {
    Box window;
    std::vector<Winner> pixels;

    explicit Winners(const Box& w)
        : window(w), pixels(w.empty() ? 0 : static_cast<std::size_t>(w.width()) * static_cast<std::size_t>(w.height())) {}

    // rank_row(r, y) is rank r's (ids, coverages) row at y, starting at column active.xmin;
    // consecutive ranks lie `stride` floats apart.
    template <typename RankRow>
    void decide_rows(int y0, int y1, const Box& active, std::size_t ranks, std::size_t stride, const IdSet* selected,
                     int threads, RankRow&& rank_row) {
        parallel_for(y0, y1 + 1, threads, [&](int from, int to) {
            for (int y = from; y < to; ++y) {
                const auto [ids, coverages] = rank_row(y);
                Winner* out = pixels.data() + static_cast<std::size_t>(y - window.ymin) * window.width() +
                              (active.xmin - window.xmin);
                for (int x = 0; x < active.width(); ++x) {
                    const Winner w = dominant(ids + x, coverages + x, ranks, stride);
                    if (w.id != kBackgroundId && (!selected || selected->contains(w.id))) out[x] = w;
                }
            }
        }, 8);
    }

    // Labels by ascending ID, with what each one wins.
    LabelMap numbered(const Box& display_window) const {
        LabelMap map;
        map.window = window;
        map.display_window = display_window;
        std::unordered_map<Id, std::uint32_t> label_of;
        for (const Winner& w : pixels)
            if (w.id != kBackgroundId && label_of.emplace(w.id, 0).second) map.table.push_back({w.id, 0, 0.0});
        std::sort(map.table.begin(), map.table.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
        for (std::size_t k = 0; k < map.table.size(); ++k) label_of[map.table[k].id] = static_cast<std::uint32_t>(k + 1);
        map.labels.assign(pixels.size(), 0);
        for (std::size_t i = 0; i < pixels.size(); ++i) {
            if (pixels[i].id == kBackgroundId) continue;
            const std::uint32_t label = label_of[pixels[i].id];
            map.labels[i] = label;
            ++map.table[label - 1].pixels;
            map.table[label - 1].coverage += pixels[i].coverage;
        }
        return map;
    }
};

bool nothing_to_label(const Box& active, const IdSet* selected) {
    return active.empty() || (selected && selected->empty());
}

}  // namespace

Id dominant_id(const float* ids, const float* coverages, std::size_t count, std::size_t stride) noexcept {
    return dominant(ids, coverages, count, stride).id;
}

LabelMap compute_labels(const CryptomatteFile& file, const CryptomatteType& type, const IdSet* selected,
                        const std::optional<Box>& region, int threads_asked) {
    require_usable(file, type);
    Winners winners(region.value_or(type.display_window));
    const Box active = winners.window.intersect(type.data_window);
    if (!nothing_to_label(active, selected)) {
        const int threads = thread_count(threads_asked);
        detail::RankReader reader(file, type, threads);
        const int column = active.xmin - reader.xmin();
        // The reader's planes are one buffer: rank r + 1's row lies a fixed distance after rank r's.
        reader.for_each_block(active.ymin, active.ymax, [&](int y0, int y1) {
            const std::size_t stride = reader.rank_count() > 1 ? reader.ids(1, y0) - reader.ids(0, y0) : 0;
            winners.decide_rows(y0, y1, active, reader.rank_count(), stride, selected, threads, [&](int y) {
                return std::pair{reader.ids(0, y) + column, reader.coverages(0, y) + column};
            });
        });
    }
    return winners.numbered(type.display_window);
}

LabelMap compute_labels(const RankImage& ranks, const IdSet* selected, const std::optional<Box>& region,
                        int threads) {
    Winners winners(region.value_or(ranks.display_window()));
    const Box active = winners.window.intersect(ranks.window());
    if (!nothing_to_label(active, selected))
        winners.decide_rows(active.ymin, active.ymax, active, ranks.rank_count(), 2 * ranks.plane_size(), selected,
                            thread_count(threads), [&](int y) {
                                const std::size_t in = ranks.index(active.xmin, y);
                                return std::pair{ranks.ids(0) + in, ranks.coverages(0) + in};
                            });
    return winners.numbered(ranks.display_window());
}

}  // namespace cryptomatte
