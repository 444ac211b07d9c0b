// The poster's ranking filter, per pixel: an exact map from ID to filter weight, then
// coverage = weight / total weight, sorted by weight (ties to the smaller ID), top N kept.
#pragma once

#include <cryptomatte/id.h>
#include <cryptomatte/rank_image.h>

#include <cstddef>
#include <vector>

namespace cryptomatte::render {

struct IdWeight {
    Id id = 0;
    double weight = 0.0;
};

// A pixel sees few IDs, so a flat vector beats a hash map; the slot touched last is tried
// first because consecutive samples mostly hit the same ID.
class IdWeights {
public:
    void clear() noexcept {
        entries_.clear();
        last_ = 0;
    }
    void add(Id id, double weight) {
        if (last_ < entries_.size() && entries_[last_].id == id) {
            entries_[last_].weight += weight;
            return;
        }
        for (std::size_t i = 0; i < entries_.size(); ++i)
            if (entries_[i].id == id) {
                entries_[i].weight += weight;
                last_ = i;
                return;
            }
        last_ = entries_.size();
        entries_.push_back({id, weight});
    }
    std::vector<IdWeight>& entries() noexcept { return entries_; }
    const std::vector<IdWeight>& entries() const noexcept { return entries_; }

private:
    std::vector<IdWeight> entries_;
    std::size_t last_ = 0;
};

// Weight descending; equal weights go to the smaller ID (as 32-bit patterns).
void sort_by_rank(std::vector<IdWeight>& entries);

// Sorts `entries`, then writes the first `out.rank_count` as (ID, weight / total) at pixel
// index `at`. A pixel without any weight becomes ID 0 with coverage 1 when `empty_is_background`
// (Arnold's empty pixel), else stays all zero. Returns the coverage of the IDs left out.
double write_ranks(std::vector<IdWeight>& entries, double total, bool empty_is_background,
                   RankImage& out, std::size_t at);

}  // namespace cryptomatte::render
