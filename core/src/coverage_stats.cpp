#include <cryptomatte/coverage_stats.h>
#include <cryptomatte/parallel.h>

#include "exr/rank_reader.h"
#include "huge_pages.h"
#include "type_name.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace cryptomatte {

namespace {

// One thread's figures. IDs repeat along a row, so a small direct-mapped cache in front of the
// hash map answers most lookups.
class FigureTally {
public:
    IdFigures& at(Id id) {
        CacheEntry& cached = cache_[id % kCacheSize];
        if (cached.used && cached.id == id) return figures_[cached.index];
        const std::size_t index = index_of(id);
        cached = {true, id, index};
        return figures_[index];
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
    // The figures' index of `id`, made when new: open addressing over (ID, index) slots, ID 0
    // (the background, never tallied) marking an empty one, so a frame of a million IDs costs no
    // allocation per ID.
    std::size_t index_of(Id id) {
        if (slots_.empty()) slots_.assign(1024, {0, 0});
        std::size_t mask = slots_.size() - 1;
        for (std::size_t slot = spread(id) & mask;; slot = (slot + 1) & mask) {
            if (slots_[slot].first == id) return slots_[slot].second;
            if (slots_[slot].first != 0) continue;
            slots_[slot] = {id, static_cast<std::uint32_t>(figures_.size())};
            // Grown into huge pages: a frame of a million IDs faults in 48 MB of figures.
            if (figures_.size() == figures_.capacity()) {
                std::vector<IdFigures> bigger;
                detail::reserve_huge(bigger, std::max<std::size_t>(1024, figures_.size() * 2));
                bigger.assign(figures_.begin(), figures_.end());
                figures_.swap(bigger);
            }
            figures_.push_back({id, 0, 0.0, 0, Box{}});
            if (figures_.size() * 2 > slots_.size()) grow();
            return figures_.size() - 1;
        }
    }
    static std::size_t spread(Id id) noexcept {
        return static_cast<std::size_t>((static_cast<std::uint64_t>(id) * 0x9E3779B97F4A7C15ull) >> 20);
    }
    void grow() {
        std::vector<std::pair<Id, std::uint32_t>> old;
        detail::reserve_huge(old, slots_.size() * 2);
        old.assign(slots_.size() * 2, {0, 0});
        old.swap(slots_);
        const std::size_t mask = slots_.size() - 1;
        for (const auto& entry : old) {
            if (entry.first == 0) continue;
            std::size_t slot = spread(entry.first) & mask;
            while (slots_[slot].first != 0) slot = (slot + 1) & mask;
            slots_[slot] = entry;
        }
    }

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
    std::vector<std::pair<Id, std::uint32_t>> slots_;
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

// The threads' figures joined, by ID: every thread's, sorted by ID, the same IDs' added up.
CoverageStats joined(const Box& region, std::vector<FigureTally>& tallies) {
    CoverageStats stats{region, {}};
    std::size_t count = 0;
    for (FigureTally& tally : tallies) count += tally.figures().size();
    std::vector<IdFigures> all;
    detail::reserve_huge(all, count);
    for (FigureTally& tally : tallies) all.insert(all.end(), tally.figures().begin(), tally.figures().end());
    std::sort(all.begin(), all.end(), [](const IdFigures& a, const IdFigures& b) { return a.id < b.id; });
    detail::reserve_huge(stats.ids, all.size());
    for (const IdFigures& f : all) {
        if (stats.ids.empty() || stats.ids.back().id != f.id) {
            stats.ids.push_back(f);
            continue;
        }
        IdFigures& into = stats.ids.back();
        into.pixels += f.pixels;
        into.area += f.area;
        into.top_pixels += f.top_pixels;
        into.box = into.box.united(f.box);
    }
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
