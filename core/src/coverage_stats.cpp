#include <cryptomatte/coverage_stats.h>
#include <cryptomatte/parallel.h>

#include "exr/rank_reader.h"
#include "type_name.h"

#include <algorithm>
#include <array>
#include <unordered_map>

namespace cryptomatte {

namespace {

// One thread's figures. IDs repeat along a row, so a small direct-mapped cache in front of the
// hash map answers most lookups.
class FigureTally {
public:
    IdFigures& at(Id id) {
        CacheEntry& cached = cache_[id % kCacheSize];
        if (cached.used && cached.id == id) return figures_[cached.index];
        auto [it, added] = index_.try_emplace(id, figures_.size());
        if (added) figures_.push_back({id, 0, 0.0, 0, Box{}});
        cached = {true, id, it->second};
        return figures_[it->second];
    }

    // Every ID's figures of one pixel: `ids` and `coverages` of its ranks, `stride` apart.
    void add_pixel(const float* ids, const float* coverages, std::size_t ranks, std::size_t stride, int x, int y) {
        held_.clear();
        for (std::size_t r = 0; r < ranks; ++r) {
            const Id id = id_from_float(ids[r * stride]);
            const float coverage = coverages[r * stride];
            if (id == kBackgroundId || coverage == 0.0f) continue;
            auto it = std::find_if(held_.begin(), held_.end(), [id](const Held& h) { return h.id == id; });
            if (it == held_.end()) held_.push_back({id, coverage});
            else it->coverage += coverage;  // the same ID in two ranks (Blender)
        }
        if (held_.empty()) return;
        const Held* top = &held_.front();
        for (const Held& h : held_) {
            IdFigures& f = at(h.id);
            ++f.pixels;
            f.area += h.coverage;
            f.box = f.box.united(Box{x, y, x, y});
            if (h.coverage > top->coverage || (h.coverage == top->coverage && h.id < top->id)) top = &h;
        }
        ++at(top->id).top_pixels;
    }

    std::vector<IdFigures>& figures() noexcept { return figures_; }

private:
    static constexpr std::size_t kCacheSize = 64;
    struct CacheEntry {
        bool used = false;
        Id id = 0;
        std::size_t index = 0;
    };
    struct Held {
        Id id;
        float coverage;
    };
    std::array<CacheEntry, kCacheSize> cache_{};
    std::unordered_map<Id, std::size_t> index_;
    std::vector<IdFigures> figures_;
    std::vector<Held> held_;
};

// Rows [y0, y1] of `active`, split between the threads; row(y) gives rank 0's ID and coverage
// rows at active.xmin, the other ranks `stride` floats apart.
template <typename Row>
void tally_rows(int y0, int y1, const Box& active, std::size_t ranks, std::size_t stride, int threads,
                std::vector<FigureTally>& tallies, Row&& row) {
    parallel_chunks(y0, y1 + 1, 4, threads, [&](int from, int to, int slot) {
        FigureTally& tally = tallies[static_cast<std::size_t>(slot)];
        for (int y = from; y < to; ++y) {
            const auto [ids, coverages] = row(y);
            for (int x = active.xmin; x <= active.xmax; ++x) {
                const auto column = static_cast<std::size_t>(x - active.xmin);
                tally.add_pixel(ids + column, coverages + column, ranks, stride, x, y);
            }
        }
    });
}

// The threads' figures joined, by ID.
CoverageStats joined(const Box& region, std::vector<FigureTally>& tallies) {
    std::unordered_map<Id, IdFigures> all;
    for (FigureTally& tally : tallies)
        for (const IdFigures& f : tally.figures()) {
            auto [it, added] = all.try_emplace(f.id, f);
            if (added) continue;
            IdFigures& into = it->second;
            into.pixels += f.pixels;
            into.area += f.area;
            into.top_pixels += f.top_pixels;
            into.box = into.box.united(f.box);
        }
    CoverageStats stats{region, {}};
    stats.ids.reserve(all.size());
    for (auto& [id, f] : all) stats.ids.push_back(f);
    std::sort(stats.ids.begin(), stats.ids.end(), [](const IdFigures& a, const IdFigures& b) { return a.id < b.id; });
    return stats;
}

}  // namespace

const IdFigures* CoverageStats::find(Id id) const noexcept {
    const auto it = std::lower_bound(ids.begin(), ids.end(), id, [](const IdFigures& f, Id v) { return f.id < v; });
    return it != ids.end() && it->id == id ? &*it : nullptr;
}

CoverageStats coverage_stats(const CryptomatteFile& file, const CryptomatteType& type,
                             const std::optional<Box>& region, int threads_asked) {
    require_usable(file, type);
    const Box wanted = region.value_or(type.display_window);
    const Box active = wanted.intersect(type.data_window);
    const int threads = thread_count(threads_asked);
    std::vector<FigureTally> tallies(static_cast<std::size_t>(threads));
    if (!active.empty() && type.rank_count() > 0) {
        detail::RankReader reader(file, type, threads);
        const int column = active.xmin - reader.xmin();
        reader.for_each_block(active.ymin, active.ymax, [&](int y0, int y1) {
            // The reader's planes are one buffer: rank r + 1's row lies a fixed distance after rank r's.
            const std::size_t stride = reader.rank_count() > 1 ? reader.ids(1, y0) - reader.ids(0, y0) : 0;
            tally_rows(y0, y1, active, reader.rank_count(), stride, threads, tallies, [&](int y) {
                return std::pair{reader.ids(0, y) + column, reader.coverages(0, y) + column};
            });
        });
    }
    return joined(active, tallies);
}

CoverageStats coverage_stats(const RankImage& ranks, const std::optional<Box>& region, int threads_asked) {
    const Box wanted = region.value_or(ranks.display_window());
    const Box active = wanted.intersect(ranks.window());
    const int threads = thread_count(threads_asked);
    std::vector<FigureTally> tallies(static_cast<std::size_t>(threads));
    if (!active.empty() && ranks.rank_count() > 0)
        tally_rows(active.ymin, active.ymax, active, ranks.rank_count(), 2 * ranks.plane_size(), threads, tallies,
                   [&](int y) {
                       const std::size_t at = ranks.index(active.xmin, y);
                       return std::pair{ranks.ids(0) + at, ranks.coverages(0) + at};
                   });
    return joined(active, tallies);
}

}  // namespace cryptomatte
